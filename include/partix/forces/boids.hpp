#pragma once
/// \file
/// Reynolds' boids: separation, alignment and cohesion from the neighbours
/// within a radius (or the k nearest), with a field of view, a steering
/// limit, speed bounds, optional Vicsek-style heading noise, and periodic,
/// soft-walled or open worlds, in 2D or 3D. Or, as a second rule set, the
/// zone model of Couzin et al. (2002): repulsion, orientation and attraction
/// zones, a blind angle behind, constant speed and a maximum turning rate.
/// Uniform mass: a flock allocates no mass array.
#include <cstdint>

#include "partix/core/vec3.hpp"
#include "partix/forces/force_kernel.hpp"
#include "partix/plugin/descs.hpp"

namespace partix {

enum class FlockBoundary : std::uint8_t { Periodic, Walls, Open };
/// Reynolds: weighted steering sums. Zones: Couzin, Krause, James, Ruxton &
/// Franks (2002), J. theor. Biol. 218, 1-11.
enum class FlockRules : std::uint8_t { Reynolds, Zones };

struct BoidsDesc {
  static constexpr std::string_view kType = "boids";
  double radius = 1.0;             ///< interaction radius of alignment and cohesion, length
  double separation_radius = 0.3;  ///< separation acts within this (<= radius), length
  double separation = 1.5;         ///< weight of separation (sum of -d/|d|^2)
  double alignment = 1.0;          ///< weight of alignment (mean neighbour velocity - own), 1/time
  double cohesion = 1.0;           ///< weight of cohesion (offset to the neighbours' centre), 1/time^2
  double fov_cos = -1.0;           ///< cosine of the half-angle of view; -1 sees all around
  double max_force = 10.0;         ///< steering acceleration limit, length/time^2
  double min_speed = 0.5;          ///< speeds are kept in [min_speed, max_speed], length/time
  double max_speed = 2.0;
  int topological = 0;  ///< > 0: the k nearest (k-d tree) instead of the radius
  double noise = 0.0;   ///< Vicsek noise in [0, 1]: heading turned by up to noise * pi each step
  int dimensions = 3;   ///< 2: motion in the z = const plane
  FlockBoundary boundary = FlockBoundary::Periodic;
  Vec3 box_min{0.0, 0.0, 0.0};  ///< periodic box, or the walls
  Vec3 box_max{10.0, 10.0, 10.0};
  double wall_margin = 1.0;     ///< soft walls push back within this distance, length
  double wall_strength = 20.0;  ///< push per unit depth, 1/time^2
  std::uint64_t seed = 1;       ///< noise stream (set to the scene's seed when built from a scene)
  FlockRules rules = FlockRules::Reynolds;
  /// Zones: an agent turns away from neighbours within repulsion_radius
  /// (and heeds nothing else); otherwise it aligns with those within
  /// orientation_radius and moves toward those within `radius` (the zone of
  /// attraction), averaging the two unit directions. fov_cos is the blind
  /// angle (Couzin's field of perception is twice its half-angle).
  double repulsion_radius = 1.0;          ///< length
  double orientation_radius = 3.0;        ///< length, >= repulsion_radius and <= radius
  double turn_rate = 0.6981317007977318;  ///< most turning per time, rad/time (40 degrees/s)
  double speed = 3.0;                     ///< the constant speed, length/time
  double direction_noise = 0.05;          ///< sd of the Gaussian error of the desired direction each step, rad
  /// The paper's time step: the turn of one step (the scene's dt when built
  /// from a scene; a host sets it). A step h shorter than tau (one landing
  /// on an output time) applies h / tau of the turn.
  double tau = 0.1;
  std::unique_ptr<ForceKernel> build(BuildContext& c) const;
  void check(const SceneDesc& s, Keys& k) const;
};

class Boids final : public ForceKernel {
 public:
  explicit Boids(const BoidsDesc& d);
  std::string_view name() const override { return "boids"; }
  std::string describe() const override;
  KernelNeeds needs() const override;
  void accumulate(const ForceState& s, double* a) const override;
  bool constrain(ParticleStore& store, std::int64_t step, double dt) const override;
  void measures(const ForceState& s, std::vector<std::pair<std::string, double>>& out) const override;
  const BoidsDesc& desc() const { return d_; }
  PeriodicBox box() const;

 private:
  BoidsDesc d_;
};

/// Order parameters of a flock (also used by tests and benchmarks).
struct FlockMeasures {
  double polarisation = 0.0;      ///< |sum of unit headings| / N
  double milling = 0.0;           ///< |sum of unit(r - c) x heading| / N
  double gyration_radius = 0.0;   ///< sqrt(mean |r - c|^2)
  double mean_nn_distance = 0.0;  ///< mean distance to the nearest other agent
  double clusters = 0.0;          ///< connected groups within the interaction radius
};
FlockMeasures measure_flock(const ParticleStore& store, const PeriodicBox& box, double radius);

}  // namespace partix
