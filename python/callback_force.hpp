#pragma once
// A force kernel written in Python: the slow path, for forces the engine
// does not have. Each evaluation takes the GIL, copies the state into NumPy
// arrays and calls the function.
#include <pybind11/pybind11.h>

#include <string>

#include "partix/forces/force_kernel.hpp"

namespace partix::python {

class CallbackForce final : public ForceKernel {
 public:
  /// f(t, x, v) returns an (N, 3) array: forces (divided by each mass
  /// here) or, with `accelerations`, accelerations.
  CallbackForce(pybind11::function f, bool accelerations, std::string name);
  ~CallbackForce() override;
  std::string_view name() const override { return name_; }
  std::string describe() const override;
  void accumulate(const ForceState& s, double* a) const override;
  /// Nothing is known of it: the energy is no conservation check.
  bool conservative() const override { return false; }

 private:
  pybind11::function f_;
  bool accelerations_;
  std::string name_;
};

}  // namespace partix::python
