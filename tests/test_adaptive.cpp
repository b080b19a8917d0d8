// Adaptive methods: orders of the embedded pairs and of step doubling with
// the step pinned, the controller's rules, and the work counters.
#include <gtest/gtest.h>

#include <cmath>

#include "test_util.hpp"

namespace partix {
namespace {

// A scene whose adaptive method takes exactly dt every step: the tolerance
// is never binding and dt_max pins the step, so the propagated solution's
// order shows.
SceneDesc pinned_step(const std::string& method, double dt, bool richardson = false) {
  SceneDesc s = test::oscillator_scene(method, dt);
  s.system.integrator_options.adaptive = {.rtol = 0.5, .atol = 1e300, .dt_max = dt, .richardson = richardson};
  return s;
}

double pinned_error(const std::string& method, int steps, bool richardson) {
  const double T = 5.0;
  auto sys = build_system(pinned_step(method, T / steps, richardson));
  for (int k = 0; k < steps; ++k) sys->step();
  EXPECT_NEAR(sys->time(), T, 1e-12);
  const ParticleStore& s = sys->store();
  return std::hypot(s.component(Attr::Position, 0)[1] - std::cos(T), s.component(Attr::Velocity, 0)[1] + std::sin(T));
}

double pinned_order(const std::string& method, bool richardson = false) {
  const double e1 = pinned_error(method, 50, richardson), e2 = pinned_error(method, 200, richardson);
  return std::log2(e1 / e2) / 2.0;
}

TEST(Adaptive, PropagatedOrders) {
  EXPECT_NEAR(pinned_order("dopri5"), 5.0, 0.2);
  EXPECT_NEAR(pinned_order("bs32"), 3.0, 0.15);
  EXPECT_NEAR(pinned_order("doubling"), 4.0, 0.15);       // base rk4
  EXPECT_NEAR(pinned_order("doubling", true), 5.0, 0.2);  // Richardson: one order more
  EXPECT_EQ(make_integrator("dopri5")->order(), 5);
  EXPECT_EQ(make_integrator("bs32")->order(), 3);
}

// Global error at T = 5 of the unit oscillator at a given rtol.
double tolerance_error(const std::string& method, double rtol, StepCounters* c = nullptr) {
  SceneDesc s = test::oscillator_scene(method, 1e-3);
  s.system.integrator_options.adaptive.rtol = rtol;
  s.system.integrator_options.adaptive.atol = rtol;
  auto sys = build_system(s);
  const double T = 5.0;
  while (sys->time() < T) {
    sys->set_dt(std::min(sys->dt(), T - sys->time()));
    sys->step();
  }
  if (c) *c = sys->counters();
  const ParticleStore& st = sys->store();
  return std::hypot(st.component(Attr::Position, 0)[1] - std::cos(T), st.component(Attr::Velocity, 0)[1] + std::sin(T));
}

TEST(Adaptive, ErrorFollowsTheTolerance) {
  for (const char* m : {"dopri5", "bs32", "doubling"}) {
    double prev = 1.0;
    for (double tol : {1e-4, 1e-6, 1e-8, 1e-10}) {
      const double e = tolerance_error(m, tol);
      // Global error within a modest multiple of the local tolerance, and
      // falling as the tolerance falls.
      EXPECT_LT(e, 100.0 * tol) << m << " tol " << tol;
      EXPECT_LT(e, prev) << m << " tol " << tol;
      prev = e;
    }
  }
}

TEST(Adaptive, CountersAndFirstSameAsLast) {
  StepCounters c;
  tolerance_error("dopri5", 1e-8, &c);
  EXPECT_GT(c.accepted, 10);
  // One evaluation for the initial state, then 6 per attempt (7 stages,
  // the first reused from the previous step's last).
  EXPECT_EQ(c.evaluations, 1 + 6 * (c.accepted + c.rejected));
  tolerance_error("bs32", 1e-6, &c);
  EXPECT_EQ(c.evaluations, 1 + 3 * (c.accepted + c.rejected));
  // Step doubling on rk4: per attempt 3 + 3 + 4 (the big step and the
  // first half share a(x0); rk4 does not return the end state's
  // accelerations, so the second half and every new step evaluate them).
  tolerance_error("doubling", 1e-6, &c);
  EXPECT_EQ(c.evaluations, c.accepted + 10 * (c.accepted + c.rejected));
}

TEST(Adaptive, ControllerRejectsShrinksAndDoesNotGrowAfterRejection) {
  SceneDesc s = test::oscillator_scene("dopri5", 3.0);  // far too large a first try
  s.system.integrator_options.adaptive.rtol = 1e-8;
  auto sys = build_system(s);
  sys->step();
  const StepCounters c = sys->counters();
  EXPECT_GE(c.rejected, 1);
  const double taken = sys->time();
  EXPECT_LT(taken, 3.0);
  EXPECT_GE(taken, 3.0 * std::pow(0.2, static_cast<double>(c.rejected)) * (1 - 1e-12));
  EXPECT_LE(sys->dt(), taken);  // no growth right after a rejection
}

TEST(Adaptive, GrowthIsClampedAtTen) {
  SceneDesc s = test::oscillator_scene("dopri5", 1e-9);  // error ~ 0: the factor saturates
  auto sys = build_system(s);
  double t_prev = 0.0, dt_prev = 1e-9;
  for (int k = 0; k < 3; ++k) {
    sys->step();
    EXPECT_DOUBLE_EQ(sys->time() - t_prev, dt_prev);
    EXPECT_DOUBLE_EQ(sys->dt(), 10.0 * dt_prev);
    t_prev = sys->time();
    dt_prev = sys->dt();
  }
}

TEST(Adaptive, StepSizeUnderflowStopsTheRun) {
  SceneDesc s = test::oscillator_scene("dopri5", 0.1);
  s.system.integrator_options.adaptive.rtol = 1e-300;  // unreachable
  s.system.integrator_options.adaptive.atol = 0.0;
  auto sys = build_system(s);
  EXPECT_THROW(
      {
        for (int k = 0; k < 1000; ++k) sys->step();
      },
      SolverError);
}

TEST(Adaptive, DoublingRejectsAnAdaptiveBase) {
  IntegratorOptions o;
  o.adaptive.base = "dopri5";
  EXPECT_THROW(make_integrator("doubling", o), std::invalid_argument);
}

}  // namespace
}  // namespace partix
