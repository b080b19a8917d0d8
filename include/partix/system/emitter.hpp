#pragma once
/// \file
/// Emitters create particles at a rate, with seeded position, velocity and
/// lifetime distributions. Values are a pure function of (seed, emitter,
/// particle id), so emission is the same for any thread count. Where the
/// particles appear is the emitter's shape, a plug-in (emit/shapes.hpp).
#include <cstdint>
#include <string>

#include "partix/core/particle_store.hpp"
#include "partix/core/vec3.hpp"
#include "partix/emit/shapes.hpp"
#include "partix/plugin/descs.hpp"
#include "partix/scene/fills.hpp"

namespace partix {

struct EmitterDesc {
  double rate = 100.0;                 ///< particles per unit time
  double start = 0.0;                  ///< time emission starts
  double stop = 1e300;                 ///< time emission stops
  EmitShapeDesc shape = PointShape{};  ///< where particles appear
  Vec3 direction{0.0, 0.0, 1.0};       ///< mean velocity direction (a disk's normal too)
  double speed = 1.0;                  ///< mean speed
  double speed_spread = 0.0;           ///< speed uniform in speed +- spread
  double cone_angle = 0.0;             ///< half-angle of the velocity cone, degrees
  double lifetime = 1e300;             ///< mean lifetime (time units)
  double lifetime_spread = 0.0;        ///< lifetime uniform in lifetime +- spread
  double mass = 0.0;                   ///< per-particle mass (0: the uniform mass)
  double radius_particle = 0.0;        ///< particle radius where the scene has radii
  std::vector<AttributeFill> set{};    ///< per-particle attribute values (by particle id; after radius_particle)
};

class Emitter {
 public:
  Emitter(const EmitterDesc& d, std::uint64_t seed, std::uint64_t stream) : d_(d), seed_(seed), stream_(stream) {}
  /// Emits the particles due in (t, t + dt]; returns how many.
  std::size_t emit(ParticleStore& store, double t, double dt);
  const EmitterDesc& desc() const { return d_; }
  /// Fractional particles owed: part of the state (restored when a step fails).
  double carry() const { return carry_; }
  void set_carry(double c) { carry_ = c; }

 private:
  EmitterDesc d_;
  std::uint64_t seed_;
  std::uint64_t stream_;
  double carry_ = 0.0;  ///< fractional particles owed (keeps rate * time exact)
};

}  // namespace partix
