#pragma once
/// \file
/// External electric and magnetic fields and the Lorentz force
/// a = (q/m) (E(x) + v x B(x)) on charged particles (the `charge`
/// attribute). Each field is uniform or one of a few analytic shapes about
/// a centre c (r = x - c):
///
/// - E "uniform": E = E0.
/// - E "quadrupole": the Penning trap's electrostatic potential
///   phi = V0 (2 z^2 - x^2 - y^2) / (4 d^2), so E = V0 / (2 d^2) (x, y, -2 z);
///   axial frequency omega_z^2 = q V0 / (m d^2).
/// - E "harmonic": phi = (s_x x^2 + s_y y^2 + s_z z^2) / 2, E = -(s_x x, s_y y, s_z z):
///   a Paul trap's time-averaged pseudopotential, omega_i^2 = q s_i / m.
/// - B "uniform": B = B0.
/// - B "bottle": the paraxial magnetic mirror along z,
///   B_z = B0 (1 + z^2 / L^2), B_x = -B0 x z / L^2, B_y = -B0 y z / L^2
///   (divergence-free).
/// - B "dipole": B = 3 (m.r) r / |r|^5 - m / |r|^3 (moment m, the mu0/4pi
///   factor absorbed in m).
///
/// The magnetic part does no work; the potential energy is q phi(x).
#include <cstdint>
#include <memory>
#include <string_view>

#include "partix/core/vec3.hpp"
#include "partix/forces/force_kernel.hpp"
#include "partix/plugin/descs.hpp"

namespace partix {

enum class ElectricShape : std::uint8_t { None, Uniform, Quadrupole, Harmonic };
enum class MagneticShape : std::uint8_t { None, Uniform, Bottle, Dipole };

struct EmFieldDesc {
  static constexpr std::string_view kType = "em_field";
  Vec3 center{0.0, 0.0, 0.0};  ///< c, length
  ElectricShape electric = ElectricShape::None;
  Vec3 E{0.0, 0.0, 0.0};          ///< uniform E, force/charge
  double V0 = 0.0;                ///< quadrupole: potential difference, energy/charge
  double d = 1.0;                 ///< quadrupole: trap size, length
  Vec3 stiffness{0.0, 0.0, 0.0};  ///< harmonic: s_x, s_y, s_z, force/(charge length)
  MagneticShape magnetic = MagneticShape::None;
  Vec3 B{0.0, 0.0, 0.0};       ///< uniform B, force time/(charge length)
  double B0 = 0.0;             ///< bottle: field on the axis at z = 0
  double L = 1.0;              ///< bottle: B doubles at |z| = L, length
  Vec3 moment{0.0, 0.0, 1.0};  ///< dipole moment m (times mu0/4pi)
  AttrSet attributes() const { return {Attr::Charge}; }
  std::unique_ptr<ForceKernel> build(BuildContext&) const;
};

class EmField final : public ForceKernel {
 public:
  explicit EmField(const EmFieldDesc& d) : d_(d) {}
  std::string_view name() const override { return "em_field"; }
  std::string describe() const override;
  KernelNeeds needs() const override;
  void accumulate(const ForceState& s, double* a) const override;
  bool has_potential() const override { return d_.electric != ElectricShape::None; }
  double potential(const ForceState& s) const override;
  bool particle_energies(const ForceState& s, double* e) const override;
  /// The magnetic part does no work, so a pure B field conserves energy.
  bool conservative() const override { return true; }
  bool has_magnetic() const override { return d_.magnetic != MagneticShape::None; }
  void magnetic(const ForceState& s, double* omega) const override;
  /// The fields at a point (tests, probes).
  Vec3 electric_field(const Vec3& x) const;
  Vec3 magnetic_field(const Vec3& x) const;
  /// The electric potential at a point.
  double electric_potential(const Vec3& x) const;

 private:
  EmFieldDesc d_;
};

}  // namespace partix
