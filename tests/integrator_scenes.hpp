#pragma once
// Scenes of the stability suite and the adaptive / implicit tests, built
// through the public API (shared with bench/bench_work_precision.cpp).
#include <cmath>
#include <numbers>
#include <string>

#include "partix/partix_scene.hpp"

namespace partix::test {

// x' = -k x as the velocity of one free body under linear drag k m
// (m = 1): v(t) = v0 exp(-k t), the scalar test equation of stability theory.
inline SceneDesc decay_scene(const std::string& integrator, double k, double dt) {
  SceneDesc s;
  s.system.dt = dt;
  s.system.integrator = integrator;
  s.bodies.push_back({.position = {0, 0, 0}, .velocity = {1, 0, 0}});
  s.forces.push_back(DragDesc{.linear = k, .quadratic = 0.0});
  return s;
}

// Undamped oscillator of angular frequency w: unit mass on a zero-rest
// spring of stiffness w^2 to a pinned anchor, x(0) = 1, v(0) = 0.
inline SceneDesc fast_oscillator_scene(const std::string& integrator, double w, double dt) {
  SceneDesc s;
  s.system.dt = dt;
  s.system.integrator = integrator;
  s.bodies.push_back({.position = {0, 0, 0}, .pinned = true});
  s.bodies.push_back({.position = {1, 0, 0}});
  s.forces.push_back(SpringsDesc{.stiffness = w * w, .damping = 0.0, .rest_length = 0.0, .pairs = {{0, 1}}});
  return s;
}

// The stiff chain: N = 10 masses m between two walls (pinned particles 0
// and 11), 11 springs of stiffness ks resting at spacing 0.1, displaced
// alternately by +-amplitude along the chain, which loads every mode with
// odd index and the fastest, w_N, most of all.
inline constexpr int kChainMasses = 10;
inline constexpr double kChainKs = 1e4;
inline constexpr double kChainMass = 1e-2;

inline SceneDesc stiff_chain_scene(const std::string& integrator, double dt, double amplitude = 1e-3) {
  SceneDesc s;
  s.system.dt = dt;
  s.system.integrator = integrator;
  s.system.uniform_mass = kChainMass;
  SpringsDesc sp{.stiffness = kChainKs, .damping = 0.0, .rest_length = 0.1, .pairs = {}};
  for (int k = 0; k <= kChainMasses + 1; ++k) {
    const bool wall = k == 0 || k == kChainMasses + 1;
    const double dx = wall ? 0.0 : (k % 2 ? amplitude : -amplitude);
    s.bodies.push_back({.position = {0.1 * k + dx, 0, 0}, .pinned = wall});
    if (k > 0) sp.pairs.push_back({static_cast<std::uint32_t>(k - 1), static_cast<std::uint32_t>(k)});
  }
  s.forces.push_back(sp);
  return s;
}

// w_j = 2 sqrt(ks/m) sin(j pi / (2 (N + 1))): the chain's normal modes.
inline double chain_omega(int j) {
  return 2.0 * std::sqrt(kChainKs / kChainMass) * std::sin(j * std::numbers::pi / (2.0 * (kChainMasses + 1)));
}

// Largest displacement of any chain mass from its rest position.
inline double chain_displacement(const ParticleStore& st) {
  double m = 0.0;
  for (int k = 1; k <= kChainMasses; ++k) m = std::max(m, std::abs(st.component(Attr::Position, 0)[k] - 0.1 * k));
  return m;
}

}  // namespace partix::test
