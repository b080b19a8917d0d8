#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "test_util.hpp"

namespace partix {
namespace {

// A vertical chain pinned at the top relaxes (spring damping + drag) to the
// discrete equilibrium: spring j carries the weight of the n - j particles
// below it, so its extension is (n - j) m g / ks.
TEST(Physics, HangingChainStaticSagMatchesEquilibrium) {
  const int n = 20;
  const double m = 0.05, ks = 500.0, g = 9.81, spacing = 0.1;
  SceneDesc s;
  s.system.dt = 1e-3;
  s.system.integrator = "semi-implicit-euler";
  s.system.uniform_mass = m;
  s.generators.push_back(RopeDesc{.count = n,
                                  .start = {0, 0, 0},
                                  .end = {0, 0, -spacing * (n - 1)},
                                  .stiffness = ks,
                                  .damping = 2.0,
                                  .pin_start = true});
  s.forces.push_back(UniformFieldDesc{.g = {0, 0, -g}});
  s.forces.push_back(DragDesc{.linear = 0.05});
  auto sys = build_system(s);
  for (int k = 0; k < 20000; ++k) sys->step();
  const ParticleStore& st = sys->store();
  double z_expected = 0.0;
  for (int k = 1; k < n; ++k) {
    z_expected -= spacing + (n - k) * m * g / ks;
    const double sag_expected = -z_expected - spacing * k;  // extension above particle k
    const double sag = -st.component(Attr::Position, 2)[k] - spacing * k;
    EXPECT_NEAR(sag, sag_expected, 0.01 * sag_expected) << "particle " << k;
  }
  EXPECT_LT(sys->diagnostics().kinetic, 1e-10);  // really at rest
}

SceneDesc fountain(double rate, double lifetime, double dt) {
  SceneDesc s;
  s.system.dt = dt;
  s.system.integrator = "semi-implicit-euler";
  s.emitters.push_back(EmitterDesc{
      .rate = rate, .shape = SphereShape{.radius = 0.1}, .speed = 5.0, .cone_angle = 20.0, .lifetime = lifetime});
  s.forces.push_back(UniformFieldDesc{});
  s.colliders.push_back(PlaneDesc{});
  return s;
}

TEST(Physics, FountainEmitsAndCullsAtRateTimesTime) {
  const double rate = 1000.0, lifetime = 0.5, dt = 0.01;
  auto sys = build_system(fountain(rate, lifetime, dt));
  std::set<std::uint64_t> seen;
  for (int k = 1; k <= 200; ++k) {
    sys->step();
    const double t = k * dt;
    EXPECT_NEAR(static_cast<double>(sys->emitted()), rate * t, 1.0);
    EXPECT_EQ(sys->emitted() - sys->culled(), sys->store().size());
    if (t > lifetime + dt) {
      EXPECT_NEAR(static_cast<double>(sys->store().size()), rate * lifetime, rate * dt + 1);
    }
    for (std::size_t i = 0; i < sys->store().size(); ++i) seen.insert(sys->store().ids()[i]);
  }
  // Ids are unique and never reused: every id ever seen is below the count.
  EXPECT_EQ(seen.size(), sys->emitted());
  EXPECT_EQ(*seen.rbegin() + 1, sys->emitted());
  for (std::size_t i = 1; i < sys->store().size(); ++i) EXPECT_LT(sys->store().ids()[i - 1], sys->store().ids()[i]);
}

TEST(Physics, FountainParticlesStayAboveTheGround) {
  auto sys = build_system(fountain(2000.0, 3.0, 0.005));
  for (int k = 0; k < 400; ++k) {
    sys->step();
    const double* z = sys->store().component(Attr::Position, 2);
    for (std::size_t i = 0; i < sys->store().size(); ++i) ASSERT_GE(z[i], 0.0);
  }
}

TEST(Physics, CullingByBoundsRemovesLeavers) {
  SceneDesc s;
  s.system.dt = 0.1;
  s.system.cull = {.bounds_min = Vec3{-1, -1, -1}, .bounds_max = Vec3{1, 1, 1}};
  for (int k = 0; k < 10; ++k) s.bodies.push_back({.position = {0, 0, 0}, .velocity = {0.5 * k, 0, 0}});
  auto sys = build_system(s);
  sys->step();  // x = 0.05 k: all inside
  EXPECT_EQ(sys->store().size(), 10u);
  for (int k = 0; k < 9; ++k) sys->step();  // x = 0.5 k at t = 1: k >= 3 are out
  EXPECT_EQ(sys->store().size(), 3u);
  EXPECT_EQ(sys->culled(), 7u);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(sys->store().ids()[i], i);
}

TEST(Physics, PinnedParticlesDoNotMove) {
  auto sys = build_system(test::oscillator_scene("rk4", 0.01));
  for (int k = 0; k < 100; ++k) sys->step();
  for (int c = 0; c < 3; ++c) EXPECT_EQ(sys->store().component(Attr::Position, c)[0], 0.0);
}

TEST(Physics, DiagnosticsSumMomentumAndAngularMomentum) {
  SceneDesc s;
  s.bodies.push_back({.position = {1, 0, 0}, .velocity = {0, 2, 0}, .mass = 3.0});
  s.bodies.push_back({.position = {0, 1, 0}, .velocity = {1, 0, 1}});
  auto sys = build_system(s);
  const Diagnostics d = sys->diagnostics();
  EXPECT_DOUBLE_EQ(d.kinetic, 0.5 * 3 * 4 + 0.5 * 2);
  EXPECT_EQ(d.momentum, (Vec3{1, 6, 1}));
  // L = 3 (1,0,0) x (0,2,0) + (0,1,0) x (1,0,1) = (0,0,6) + (1,0,-1)
  EXPECT_EQ(d.angular_momentum, (Vec3{1, 0, 5}));
}

}  // namespace
}  // namespace partix
