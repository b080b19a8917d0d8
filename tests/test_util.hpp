#pragma once
// Helpers shared by the tests: small systems built through the public API.
#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include "partix/partix_scene.hpp"
#include "partix/spatial/octree.hpp"

namespace partix::test {

// Sanitizer builds run the long physics at reduced size (see CMakeLists).
#ifdef PARTIX_SANITIZED
inline constexpr bool kReduced = true;
#else
inline constexpr bool kReduced = false;
#endif

// A kernel evaluated on its own, outside a System's step, at the store's
// current state: with the octree the system would build for it.
struct KernelState {
  Octree tree;
  ForceState state;
  KernelState(const ParticleStore& s, const ForceKernel& k)
      : state{s, s.vec(Attr::Position), s.vec(Attr::Velocity), 0.0} {
    const OctreeNeeds o = k.needs().octree;
    if (!o.active()) return;
    const double* x = s.vec(Attr::Position);
    tree.build(x, x + s.stride(), x + 2 * s.stride(), s.has(Attr::Mass) ? s.scalar(Attr::Mass) : nullptr,
               s.uniform_mass(), s.size(), {.leaf_size = o.leaf_size, .theta = o.theta});
    state.octree = &tree;
  }
};

// One particle's position and velocity.
inline Vec3 position(const System& s, std::size_t i) {
  const ParticleStore& st = s.store();
  return {st.component(Attr::Position, 0)[i], st.component(Attr::Position, 1)[i], st.component(Attr::Position, 2)[i]};
}
inline Vec3 velocity(const System& s, std::size_t i) {
  const ParticleStore& st = s.store();
  return {st.component(Attr::Velocity, 0)[i], st.component(Attr::Velocity, 1)[i], st.component(Attr::Velocity, 2)[i]};
}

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

// The position at time t on the orbit of kepler_scene (a = 1, GM = 1, from
// pericentre along +y), by Newton's method on Kepler's equation (e < 1).
inline Vec3 kepler_position(double e, double t) {
  double E = t;
  for (int k = 0; k < 60; ++k) E -= (E - e * std::sin(E) - t) / (1.0 - e * std::cos(E));
  return {std::cos(E) - e, std::sqrt(1.0 - e * e) * std::sin(E), 0.0};
}

}  // namespace partix::test
