#include "callback_force.hpp"

#include <pybind11/numpy.h>

#include <stdexcept>

namespace py = pybind11;

namespace partix::python {

CallbackForce::CallbackForce(py::function f, bool accelerations, std::string name)
    : f_(std::move(f)), accelerations_(accelerations), name_(std::move(name)) {}

CallbackForce::~CallbackForce() {
  // The function is a Python object: release it under the GIL, wherever the
  // system holding this kernel is destroyed.
  py::gil_scoped_acquire gil;
  f_ = py::function();
}

std::string CallbackForce::describe() const {
  py::gil_scoped_acquire gil;
  return name_ + ": Python function " + std::string(py::repr(f_)) + " returning " +
         (accelerations_ ? "accelerations" : "forces") + " (one call per evaluation)";
}

void CallbackForce::accumulate(const ForceState& s, double* a) const {
  const std::size_t n = s.n();
  const std::size_t st = s.stride();
  py::gil_scoped_acquire gil;
  // Copies: the state may be an integrator stage whose buffers a kept
  // array must not outlive.
  py::array_t<double> x({static_cast<py::ssize_t>(n), py::ssize_t{3}});
  py::array_t<double> v({static_cast<py::ssize_t>(n), py::ssize_t{3}});
  auto xm = x.mutable_unchecked<2>();
  auto vm = v.mutable_unchecked<2>();
  for (std::size_t i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) {
      xm(static_cast<py::ssize_t>(i), c) = s.x[c * st + i];
      vm(static_cast<py::ssize_t>(i), c) = s.v[c * st + i];
    }
  py::object result = f_(s.t, x, v);
  auto f = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(result);
  if (!f || f.ndim() != 2 || static_cast<std::size_t>(f.shape(0)) != n || f.shape(1) != 3)
    throw std::invalid_argument("force '" + name_ + "': the function must return an array of shape (" +
                                std::to_string(n) + ", 3), not " + std::string(py::repr(result)).substr(0, 80));
  auto r = f.unchecked<2>();
  for (std::size_t i = 0; i < n; ++i) {
    const double m = accelerations_ ? 1.0 : s.mass(i);
    for (int c = 0; c < 3; ++c) a[c * st + i] += r(static_cast<py::ssize_t>(i), c) / m;
  }
}

}  // namespace partix::python
