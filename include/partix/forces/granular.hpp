#pragma once
/// \file
/// Granular contacts: the soft-sphere discrete-element method (DEM) of
/// LAMMPS `pair granular`, LIGGGHTS and MercuryDPM users.
///
/// Spheres i, j of radii r_i, r_j overlap by delta = r_i + r_j - |x_i - x_j|.
/// The normal force along n (from j to i) is a spring and a dashpot,
///   Hooke: F_n = k_n delta + c sqrt(m* k_n) d(delta)/dt
///   Hertz: F_n = K delta^(3/2) + c sqrt(m* K) delta^(1/4) d(delta)/dt,
///          K = 4/3 E* sqrt(R*),
/// never attractive (F_n >= 0) unless limit_damping is off. The dimensionless
/// damping c is found once from the requested coefficient of restitution e
/// by integrating the contact law itself, so the rebound delivers e at every
/// impact speed, clamp included. The tangential force is a spring on the
/// contact's tangential displacement (history kept per pair of particle ids,
/// across steps, reordering and removals) plus a dashpot, capped by Coulomb
/// friction mu F_n (the spring then slides); rolling resistance is a spring
/// on the relative rolling angle capped by mu_r R* F_n. Torques drive the
/// spheres' angular velocities, which the system integrates with the
/// velocities (solid spheres, I = 2/5 m r^2).
///
/// Walls (planes, boxes, spheres, finite cylinders, fixed or moving at a
/// prescribed velocity) are contact partners under the same law, with
/// infinite mass. Each particle sums its own contacts (every pair is
/// evaluated from both sides), so the result is the same with any number of
/// threads and needs no atomics.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "partix/core/vec3.hpp"
#include "partix/forces/force_kernel.hpp"
#include "partix/plugin/descs.hpp"

namespace partix {

enum class GranularModel : std::uint8_t { Hooke, Hertz };

/// A wall of the granular kernel. Its position at time t is its given
/// position moved by velocity * t.
struct GranularWall {
  enum class Kind : std::uint8_t { Plane, Box, Sphere, Cylinder };
  Kind kind = Kind::Plane;
  Vec3 point{};                ///< plane: a point on it; sphere: centre; cylinder: centre of its base
  Vec3 normal{0.0, 0.0, 1.0};  ///< plane: the side grains are on; cylinder: axis (unit)
  Vec3 min{}, max{};           ///< box corners
  double radius = 1.0;         ///< sphere, cylinder
  double height = 1.0;         ///< cylinder, along its axis from point
  bool inside = true;          ///< box, sphere, cylinder: grains kept inside (a container) or outside (an obstacle)
  bool open_top = false;       ///< box: no face at max z
  Vec3 velocity{};             ///< translation, length / time
  bool moving() const { return velocity.x != 0.0 || velocity.y != 0.0 || velocity.z != 0.0; }
};

struct GranularDesc {
  static constexpr std::string_view kType = "granular";
  GranularModel model = GranularModel::Hooke;
  double stiffness = 0.0;       ///< Hooke k_n (force / length); Hertz K / sqrt(R*) (force / length^2); 0: from material
  double youngs_modulus = 0.0;  ///< Hertz E (force / length^2), with poisson_ratio
  double poisson_ratio = 0.3;   ///< Hertz nu
  double tangential_stiffness = -1.0;  ///< Hooke k_t (force / length); < 0: 2/7 k_n. Hertz: Mindlin 8 G* sqrt(R* delta)
  double restitution = 0.5;            ///< e in (0, 1]; used when normal_damping < 0
  double normal_damping = -1.0;        ///< c directly (dimensionless, see above); < 0: from restitution
  double tangential_damping = 0.5;  ///< tangential (and rolling) dashpot as a fraction of the normal one (LAMMPS: 1/2)
  double friction = 0.5;            ///< mu (sliding)
  double rolling_friction = 0.0;    ///< mu_r (0: no rolling resistance)
  bool limit_damping = true;        ///< never attractive: F_n >= 0
  double characteristic_velocity = 1.0;  ///< impact speed of the Hertz contact-time estimate (dt guard)
  std::vector<GranularWall> walls{};
  PeriodicBox periodic{};  ///< periodic axes (a packing without walls)
  AttrSet attributes() const { return {Attr::Radius}; }
  std::unique_ptr<ForceKernel> build(BuildContext&) const;
};

/// Dimensionless damping c of the law (Hooke or Hertz, clamped or not) whose
/// head-on rebound has coefficient of restitution e, found by integrating
/// the law. Exact to about 1e-7 in e.
double granular_damping_for_restitution(GranularModel model, double e, bool limit_damping);
/// The restitution and the contact duration (in units of the law's time
/// scale: sqrt(m*/k_n) for Hooke, (m*^2 / (K^2 v))^(1/5) for Hertz) of a
/// head-on collision with dimensionless damping c.
struct GranularRebound {
  double restitution;
  double duration;
  double peak_overlap;  ///< in units of v T (impact speed times the time scale)
};
GranularRebound granular_rebound(GranularModel model, double c, bool limit_damping);

class Granular final : public ForceKernel {
 public:
  explicit Granular(const GranularDesc& d, double max_radius);
  ~Granular() override;
  std::string_view name() const override { return "granular"; }
  KernelNeeds needs() const override;
  std::string describe() const override;
  void accumulate(const ForceState& s, double* a) const override;
  bool has_potential() const override { return true; }
  /// Elastic energy of the normal springs (Hooke 1/2 k d^2, Hertz 2/5 K d^(5/2)) and of the tangential springs.
  double potential(const ForceState& s) const override;
  bool conservative() const override { return false; }  // contacts dissipate
  void on_reindex(std::span<const std::uint32_t> old_index, std::size_t old_size) override;
  void end_step(const ForceState& s, double dt) override;
  std::vector<std::uint8_t> save_state() const override;
  void restore_state(std::span<const std::uint8_t> bytes) override;
  void measures(const ForceState& s, std::vector<std::pair<std::string, double>>& out) const override;
  /// pi / the shortest contact time: a contact is half a period of its spring.
  std::optional<FrequencyHint> frequency_hint(const ForceState& s) const override;

  /// The contact history: for particle index i, the pairs it owns (it has
  /// the lower id of the pair; walls are owned by the particle).
  struct Contact {
    std::uint64_t partner;  ///< the other particle's id, or kWallId - wall face
    double slip[3];         ///< tangential spring displacement, length
    double roll[3];         ///< rolling spring angle vector times R*, length
  };
  static constexpr std::uint64_t kWallId = ~std::uint64_t{0};
  std::span<const Contact> contacts_of(std::size_t i) const;
  std::size_t contact_count() const;
  /// Bytes of the contact history (entries and offsets).
  std::size_t bytes() const;
  const GranularDesc& desc() const { return d_; }
  /// Dimensionless normal damping in use.
  double damping() const { return c_; }
  /// Shortest contact duration of the scene's particles (the dt guard's t_c).
  double contact_time(const ParticleStore& store) const;

  struct Impl;

 private:
  GranularDesc d_;
  double max_radius_;
  double c_;  ///< dimensionless normal damping
  std::unique_ptr<Impl> impl_;
};

}  // namespace partix
