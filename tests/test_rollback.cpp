// A host-safe step: a step that fails (non-finite state, solver failure)
// leaves the last good state in place, so a host can change something and
// go on; the run then matches one that never failed, bit for bit.
#include <gtest/gtest.h>

#include <memory>

#include "test_util.hpp"

namespace partix {
namespace {

// Accelerations become infinite where x > 0.5 while armed.
class Trap final : public ForceKernel {
 public:
  explicit Trap(std::shared_ptr<bool> armed) : armed_(std::move(armed)) {}
  std::string_view name() const override { return "trap"; }
  void accumulate(const ForceState& s, double* a) const override {
    if (!*armed_) return;
    for (std::size_t i = 0; i < s.n(); ++i)
      if (s.x[i] > 0.5) a[i] = std::numeric_limits<double>::infinity();
  }

 private:
  std::shared_ptr<bool> armed_;
};

struct TrapDesc {
  static constexpr std::string_view kType = "trap";
  std::shared_ptr<bool> armed;
  std::unique_ptr<ForceKernel> build(BuildContext&) const { return std::make_unique<Trap>(armed); }
};

SceneDesc scene(const std::string& integrator, std::shared_ptr<bool> armed) {
  SceneDesc s;
  s.system.dt = 0.01;
  s.system.integrator = integrator;
  // The motion is exact for dopri5, whose steps would grow tenfold each.
  s.system.integrator_options.adaptive.dt_max = 0.01;
  s.bodies.push_back({.position = {0, 0, 0}, .velocity = {1, 0, 0}});
  s.forces.push_back(UniformFieldDesc{.g = {0, 0, -1}});
  s.forces.push_back(TrapDesc{std::move(armed)});
  s.emitters.push_back(EmitterDesc{.rate = 300.0, .shape = SphereShape{.radius = 0.1}, .direction = {0, 1, 0}});
  return s;
}

struct Snapshot {
  std::uint64_t hash;
  std::size_t n;
  double time;
  std::int64_t step;
  double dt;
  std::uint64_t emitted;
};

Snapshot snap(const System& s) {
  return {test::state_hash(s.store()), s.store().size(), s.time(), s.step_index(), s.dt(), s.emitted()};
}

void expect_same(const Snapshot& a, const Snapshot& b) {
  EXPECT_EQ(a.hash, b.hash);
  EXPECT_EQ(a.n, b.n);
  EXPECT_EQ(a.time, b.time);
  EXPECT_EQ(a.step, b.step);
  EXPECT_EQ(a.dt, b.dt);
  EXPECT_EQ(a.emitted, b.emitted);
}

class Rollback : public ::testing::TestWithParam<const char*> {};

TEST_P(Rollback, FailedStepLeavesTheLastGoodStateAndTheRunGoesOnExactly) {
  auto armed = std::make_shared<bool>(true);
  auto sys = build_system(scene(GetParam(), armed));
  auto ref = build_system(scene(GetParam(), std::make_shared<bool>(false)));
  int k = 0;
  for (;; ++k) {
    const Snapshot before = snap(*sys);
    try {
      sys->step();
    } catch (const Error& e) {
      // Fixed-step methods meet the infinity as a non-finite state; an
      // adaptive one rejects the step until its size underflows.
      if (dynamic_cast<const NonFiniteError*>(&e))
        EXPECT_NE(std::string(e.what()).find("the state of the last good step is kept"), std::string::npos) << e.what();
      else
        EXPECT_NE(dynamic_cast<const SolverError*>(&e), nullptr) << e.what();
      expect_same(snap(*sys), before);
      break;
    }
    ref->step();
    ASSERT_LT(k, 200) << "the trap never fired";
  }
  EXPECT_GT(k, 10);
  expect_same(snap(*sys), snap(*ref));
  // The host disarms the cause and goes on: the same bits as a run that
  // never failed (emission included: the failed step's ids are reused).
  *armed = false;
  for (int j = 0; j < 5; ++j) sys->step(), ref->step();
  expect_same(snap(*sys), snap(*ref));
}

// Fixed-step methods (an adaptive one steps around the trap: see the solver test).
INSTANTIATE_TEST_SUITE_P(Methods, Rollback,
                         ::testing::Values("leapfrog", "rk4", "semi-implicit-euler", "yoshida4", "euler"));

TEST(Rollback, SolverFailureLeavesTheState) {
  SceneDesc s = test::kepler_scene("dopri5", 1e-3, 0.9);
  s.system.integrator_options.adaptive = {.rtol = 1e-15, .atol = 0.0, .max_rejections = 1};
  auto sys = build_system(s);
  const Snapshot before = snap(*sys);
  EXPECT_THROW(sys->step(), SolverError);
  expect_same(snap(*sys), before);
}

TEST(Rollback, OffLeavesTheFailedStateAndSaysSo) {
  auto armed = std::make_shared<bool>(true);
  SceneDesc s = scene("leapfrog", armed);
  s.system.rollback = false;
  auto sys = build_system(s);
  for (int k = 0; k < 200; ++k) {
    try {
      sys->step();
    } catch (const NonFiniteError& e) {
      EXPECT_NE(std::string(e.what()).find("simulation.rollback is off"), std::string::npos) << e.what();
      EXPECT_FALSE(std::isfinite(sys->store().component(Attr::Velocity, 0)[0]));
      return;
    }
  }
  FAIL() << "the trap never fired";
}

TEST(Rollback, EveryErrorIsAPartixError) {
  auto armed = std::make_shared<bool>(true);
  auto sys = build_system(scene("leapfrog", armed));
  try {
    for (int k = 0; k < 200; ++k) sys->step();
  } catch (const Error& e) {
    EXPECT_NE(dynamic_cast<const NonFiniteError*>(&e), nullptr);
    return;
  }
  FAIL();
}

}  // namespace
}  // namespace partix
