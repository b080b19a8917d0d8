#pragma once
#include "partix/core/vec3.hpp"
#include "partix/forces/force_kernel.hpp"
#include "partix/plugin/descs.hpp"

namespace partix {

struct UniformFieldDesc {
  static constexpr std::string_view kType = "uniform";
  Vec3 g{0.0, 0.0, -9.81};  ///< acceleration, length / time^2
  std::unique_ptr<ForceKernel> build(BuildContext&) const;
};

/// Constant acceleration g on every unpinned particle (potential -m g.x).
class UniformField final : public ForceKernel {
 public:
  explicit UniformField(const UniformFieldDesc& d) : d_(d) {}
  std::string_view name() const override { return "uniform_field"; }
  void accumulate(const ForceState& s, double* a) const override;
  bool has_jacobian() const override { return true; }
  void jacobian_product(const ForceState& s, const double* ux, const double* uv, double* out) const override;
  bool has_potential() const override { return true; }
  double potential(const ForceState& s) const override;
  bool particle_energies(const ForceState& s, double* e) const override;

 private:
  UniformFieldDesc d_;
};

}  // namespace partix
