#pragma once
#include "partix/core/vec3.hpp"
#include "partix/forces/force_kernel.hpp"
#include "partix/plugin/descs.hpp"

namespace partix {

struct CentralAttractorDesc {
  static constexpr std::string_view kType = "central";
  double gm = 1.0;         ///< G * M, length^3 / time^2
  Vec3 center{};           ///< fixed position of the point mass
  double softening = 0.0;  ///< Plummer softening length (0: exact Kepler)
  std::unique_ptr<ForceKernel> build(BuildContext&) const;
};

/// A fixed point mass: a = -GM r / (|r|^2 + eps^2)^(3/2). With eps = 0 this
/// is the Kepler problem.
class CentralAttractor final : public ForceKernel {
 public:
  explicit CentralAttractor(const CentralAttractorDesc& d) : d_(d) {}
  std::string_view name() const override { return "central_attractor"; }
  void accumulate(const ForceState& s, double* a) const override;
  bool has_jacobian() const override { return true; }
  void jacobian_product(const ForceState& s, const double* ux, const double* uv, double* out) const override;
  bool has_potential() const override { return true; }
  double potential(const ForceState& s) const override;
  bool particle_energies(const ForceState& s, double* e) const override;
  /// Unsoftened, it is the Kepler part a Wisdom-Holman map drifts exactly.
  KeplerPart kepler_part() const override {
    if (d_.softening != 0.0) return {};
    return {.fixed_gm = d_.gm, .centre = {d_.center.x, d_.center.y, d_.center.z}};
  }

 private:
  CentralAttractorDesc d_;
};

}  // namespace partix
