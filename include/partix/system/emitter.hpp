#pragma once
// Emitters create particles at a rate, with seeded position, velocity and
// lifetime distributions. Values are a pure function of (seed, emitter,
// particle id), so emission is the same for any thread count.
#include <cstdint>
#include <string>

#include "partix/core/particle_store.hpp"
#include "partix/core/vec3.hpp"

namespace partix {

enum class EmitShape : std::uint8_t { Point, Sphere, Box, Disk };

struct EmitterDesc {
  double rate = 100.0;  // particles per unit time
  double start = 0.0;   // time emission starts
  double stop = 1e300;  // time emission stops
  EmitShape shape = EmitShape::Point;
  Vec3 center{};                  // point / sphere / disk centre
  double radius = 0.0;            // sphere or disk radius
  Vec3 box_min{};                 // box shape: lower corner
  Vec3 box_max{};                 // box shape: upper corner
  Vec3 direction{0.0, 0.0, 1.0};  // mean velocity direction (disk normal too)
  double speed = 1.0;             // mean speed
  double speed_spread = 0.0;      // speed uniform in speed +- spread
  double cone_angle = 0.0;        // half-angle of the velocity cone, degrees
  double lifetime = 1e300;        // mean lifetime (time units)
  double lifetime_spread = 0.0;   // lifetime uniform in lifetime +- spread
  double mass = 0.0;              // per-particle mass (0: the uniform mass)
  double radius_particle = 0.0;   // particle radius where the scene has radii
};

class Emitter {
 public:
  Emitter(const EmitterDesc& d, std::uint64_t seed, std::uint64_t stream) : d_(d), seed_(seed), stream_(stream) {}
  // Emits the particles due in (t, t + dt]; returns how many.
  std::size_t emit(ParticleStore& store, double t, double dt);
  const EmitterDesc& desc() const { return d_; }

 private:
  EmitterDesc d_;
  std::uint64_t seed_;
  std::uint64_t stream_;
  double carry_ = 0.0;  // fractional particles owed (keeps rate * time exact)
};

}  // namespace partix
