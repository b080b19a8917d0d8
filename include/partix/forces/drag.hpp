#pragma once
#include "partix/forces/force_kernel.hpp"
#include "partix/plugin/descs.hpp"

namespace partix {

struct DragDesc {
  static constexpr std::string_view kType = "drag";
  double linear = 0.0;     ///< k1: force -k1 v, mass / time
  double quadratic = 0.0;  ///< k2: force -k2 |v| v, mass / length
  std::unique_ptr<ForceKernel> build(BuildContext&) const;
};

/// Linear and quadratic drag against a fluid at rest.
class Drag final : public ForceKernel {
 public:
  explicit Drag(const DragDesc& d) : d_(d) {}
  std::string_view name() const override { return "drag"; }
  void accumulate(const ForceState& s, double* a) const override;
  bool has_jacobian() const override { return true; }
  void jacobian_product(const ForceState& s, const double* ux, const double* uv, double* out) const override;

 private:
  DragDesc d_;
};

}  // namespace partix
