#pragma once
// Helpers shared by the tests: small systems built through the public API.
#include <cstdint>
#include <memory>
#include <vector>

#include "partix/partix.hpp"

namespace partix::test {

// A hash of the whole state (ids, positions, velocities, bitwise).
inline std::uint64_t state_hash(const ParticleStore& s) {
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&](std::uint64_t v) { h = (h ^ v) * 1099511628211ull; };
  mix(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    mix(s.ids()[i]);
    for (Attr a : {Attr::Position, Attr::Velocity})
      for (int c = 0; c < 3; ++c) {
        std::uint64_t bits;
        const double v = s.component(a, c)[i];
        std::memcpy(&bits, &v, sizeof bits);
        mix(bits);
      }
  }
  return h;
}

inline SceneDesc oscillator_scene(const std::string& integrator, double dt) {
  SceneDesc s;
  s.system.dt = dt;
  s.system.integrator = integrator;
  s.bodies.push_back({.position = {0, 0, 0}, .pinned = true});
  s.bodies.push_back({.position = {1, 0, 0}});
  s.forces.push_back(SpringsDesc{.stiffness = 1.0, .damping = 0.0, .rest_length = 0.0, .pairs = {{0, 1}}});
  return s;
}

inline SceneDesc kepler_scene(const std::string& integrator, double dt, double e) {
  SceneDesc s;
  s.system.dt = dt;
  s.system.integrator = integrator;
  s.forces.push_back(CentralAttractorDesc{.gm = 1.0});
  s.generators.push_back(OrbitDesc{.semi_major_axis = 1.0, .eccentricity = e, .gm = 1.0});
  return s;
}

}  // namespace partix::test
