// The stability advisor: each method's limit on the oscillator measured
// against its stability polynomial or the analytic interval, the stiffest
// mode of a scene against its normal-mode analysis, and a prediction that
// holds when the run is made (stable just below the limit, blown up just
// above, with the advice in the message).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <complex>
#include <limits>
#include <numbers>

#include "cli_util.hpp"
#include "partix/core/error.hpp"
#include "partix/forces/granular.hpp"
#include "partix/integrate/stability.hpp"
#include "partix/scene/loader.hpp"
#include "partix/system/stability.hpp"
#include "test_util.hpp"

namespace partix {
namespace {

using test::run_cli;
using test::shipped_scene;

// The first y > 0 where |R(iy)| exceeds 1 for a stability polynomial R with
// coefficients c (R(z) = sum c_k z^k), by a fine scan and bisection.
double imaginary_axis_limit(const std::vector<double>& c) {
  auto amp = [&](double y) {
    std::complex<double> z(0.0, y), p(0.0, 0.0), zk(1.0, 0.0);
    for (double ck : c) p += ck * zk, zk *= z;
    return std::abs(p);
  };
  double lo = 1e-3, hi = 0.0;
  for (double y = 1e-3; y < 10.0; y += 1e-3) {
    if (amp(y) > 1.0 + 1e-13) {
      hi = y;
      break;
    }
    lo = y;
  }
  for (int k = 0; k < 60; ++k) {
    const double mid = 0.5 * (lo + hi);
    (amp(mid) > 1.0 + 1e-13 ? hi : lo) = mid;
  }
  return lo;
}

TEST(StabilityAdvisor, MethodLimitsMatchTheirAnalyticIntervals) {
  // Leapfrog, semi-implicit (symplectic) Euler and Boris: |1 - h^2 w^2 / 2| <= 1.
  EXPECT_NEAR(oscillator_stability_limit("leapfrog"), 2.0, 1e-6);
  EXPECT_NEAR(oscillator_stability_limit("semi-implicit-euler"), 2.0, 1e-6);
  EXPECT_NEAR(oscillator_stability_limit("boris"), 2.0, 1e-6);
  // rk4: |1 + z + z^2/2 + z^3/6 + z^4/24| = 1 on the imaginary axis at 2 sqrt(2).
  EXPECT_NEAR(oscillator_stability_limit("rk4"), 2.0 * std::numbers::sqrt2, 1e-6);
  EXPECT_NEAR(imaginary_axis_limit({1, 1, 0.5, 1.0 / 6, 1.0 / 24}), 2.0 * std::numbers::sqrt2, 1e-6);
  // Yoshida's fourth-order composition of leapfrogs with weights w1, w0:
  // the product of the three leapfrog maps has trace 2 at h w = 1.5734
  // (Forest-Ruth's interval; computed here from the composition itself).
  {
    const double cbrt2 = std::cbrt(2.0), w1 = 1.0 / (2.0 - cbrt2), w0 = -cbrt2 / (2.0 - cbrt2);
    auto trace = [&](double hw) {
      // One leapfrog step of size s h on x'' = -w^2 x, in (x, v / w).
      auto map = [](double s) {
        const double a = s;
        return std::array<double, 4>{1 - a * a / 2, a, -a * (1 - a * a / 4), 1 - a * a / 2};
      };
      auto mul = [](const std::array<double, 4>& p, const std::array<double, 4>& q) {
        return std::array<double, 4>{p[0] * q[0] + p[1] * q[2], p[0] * q[1] + p[1] * q[3], p[2] * q[0] + p[3] * q[2],
                                     p[2] * q[1] + p[3] * q[3]};
      };
      const auto m = mul(map(w1 * hw), mul(map(w0 * hw), map(w1 * hw)));
      return m[0] + m[3];
    };
    double lo = 0.5, hi = 0.5;
    while (std::abs(trace(hi)) <= 2.0) lo = hi, hi += 1e-3;
    for (int k = 0; k < 60; ++k) {
      const double mid = 0.5 * (lo + hi);
      (std::abs(trace(mid)) <= 2.0 ? lo : hi) = mid;
    }
    EXPECT_NEAR(oscillator_stability_limit("yoshida4"), lo, 1e-5);
    EXPECT_NEAR(lo, 1.5734, 1e-4);
  }
  // Dormand-Prince's fifth-order solution: R(z) = sum_{k<=5} z^k / k! + z^6 / 600.
  EXPECT_NEAR(oscillator_stability_limit("dopri5"),
              imaginary_axis_limit({1, 1, 0.5, 1.0 / 6, 1.0 / 24, 1.0 / 120, 1.0 / 600}), 1e-4);
  // Forward Euler (|1 + i y| > 1) and the explicit midpoint rule
  // (|1 + iy - y^2/2| > 1) gain energy at any step; backward Euler never does.
  EXPECT_EQ(oscillator_stability_limit("euler"), 0.0);
  EXPECT_EQ(oscillator_stability_limit("midpoint"), 0.0);
  EXPECT_TRUE(std::isinf(oscillator_stability_limit("backward-euler")));
  EXPECT_THROW(oscillator_stability_limit("no-such-method"), std::invalid_argument);
}

TEST(StabilityAdvisor, StiffChainModeMatchesItsNormalModeAnalysis) {
  // Ten masses between walls: w_max = 2 sqrt(k/m) sin(10 pi / 22), and
  // leapfrog's step bound 2 / w_max = 1.010283e-3 (the scene's comment).
  SceneDesc scene = load_scene(shipped_scene("stiff_chain"));
  scene.system.integrator = "leapfrog";
  scene.system.dt = 1e-3;
  auto sys = build_system(scene);
  const StabilityAdvice a = advise_stability(*sys);
  const double w_max = 2.0 * std::sqrt(1e4 / 1e-2) * std::sin(10.0 * std::numbers::pi / 22.0);
  EXPECT_NEAR(a.omega / w_max, 1.0, 1e-4);
  EXPECT_NEAR(a.dt_limit / (2.0 / w_max), 1.0, 1e-4);
  EXPECT_FALSE(a.exceeded(1.0e-3));
  EXPECT_TRUE(a.exceeded(1.02e-3));
}

TEST(StabilityAdvisor, PredictionHoldsWhenTheRunIsMade) {
  // Just below the advised step the chain stays bounded; just above, it
  // blows up. The advice is a property of the scene, not a table.
  SceneDesc scene = load_scene(shipped_scene("stiff_chain"));
  scene.system.integrator = "leapfrog";
  auto probe = build_system(scene);
  const double limit = advise_stability(*probe).dt_limit;
  auto max_abs_x = [](const System& s) {
    double m = 0.0;
    for (std::size_t i = 0; i < s.store().size(); ++i) m = std::max(m, std::abs(test::position(s, i).x));
    return m;
  };
  scene.system.dt = 0.99 * limit;
  auto below = build_system(scene);
  for (int k = 0; k < 3000; ++k) below->step();
  EXPECT_LT(max_abs_x(*below), 2.0);
  scene.system.dt = 1.01 * limit;
  auto above = build_system(scene);
  bool blown_up = false;
  try {
    for (int k = 0; k < 3000; ++k) above->step();
  } catch (const NonFiniteError&) {
    blown_up = true;  // the fast mode grows by |lambda| = 1.33 a step until it overflows
  }
  EXPECT_TRUE(blown_up || max_abs_x(*above) > 1e3) << max_abs_x(*above);
}

TEST(StabilityAdvisor, Rk4OnTheUnitOscillator) {
  auto sys = build_system(test::oscillator_scene("rk4", 2.9));
  const StabilityAdvice a = advise_stability(*sys);
  EXPECT_NEAR(a.omega, 1.0, 1e-9);
  EXPECT_NEAR(a.dt_limit, 2.0 * std::numbers::sqrt2, 1e-6);
  EXPECT_TRUE(a.exceeded(2.9));
  const auto lines = a.describe(2.9);
  ASSERT_GE(lines.size(), 2u);
  EXPECT_NE(lines[1].find("blow up"), std::string::npos) << lines[1];
}

TEST(StabilityAdvisor, AdaptiveAndUnconditionalMethodsAreNotFlagged) {
  auto dp = build_system(test::oscillator_scene("dopri5", 10.0));
  EXPECT_FALSE(advise_stability(*dp).exceeded(10.0));
  auto be = build_system(test::oscillator_scene("backward-euler", 10.0));
  const StabilityAdvice a = advise_stability(*be);
  EXPECT_TRUE(std::isinf(a.dt_limit));
  EXPECT_FALSE(a.exceeded(10.0));
}

TEST(StabilityAdvisor, GranularContactGivesItsUndampedFrequency) {
  // Two grains in contact, no damping: the pair oscillates at sqrt(k / m*)
  // with m* = m / 2 while they touch.
  const double r = 0.5, m = 2.0, k = 1e4;
  SystemDesc d;
  d.dt = 1e-4;
  d.integrator = "leapfrog";
  d.uniform_mass = m;
  d.attributes = {Attr::Radius};
  d.neighbors.skin = 0.1;
  System sys(d);
  std::vector<double> x{-r, r}, zero{0, 0}, rad{r, r};
  sys.add_particles({.x = x, .y = zero, .z = zero, .radius = rad});
  sys.add_kernel(std::make_unique<Granular>(GranularDesc{.stiffness = k, .restitution = 1.0, .friction = 0.0}, r));
  const StabilityAdvice a = advise_stability(sys);
  EXPECT_NEAR(a.omega / std::sqrt(k / (0.5 * m)), 1.0, 1e-9);
  EXPECT_NE(a.source.find("granular contact"), std::string::npos) << a.source;
  EXPECT_NEAR(a.dt_limit * a.omega, 2.0, 1e-6);
}

TEST(StabilityAdvisor, GravityReportsWhatItCannotResolve) {
  SceneDesc scene = load_scene(shipped_scene("plummer"), std::vector<std::string>{"generators.0.count=200"});
  auto sys = build_system(scene);
  const StabilityAdvice a = advise_stability(*sys);
  ASSERT_EQ(a.unresolved.size(), 1u);
  EXPECT_FALSE(a.unresolved[0].bounds_stability);
  EXPECT_TRUE(std::isfinite(a.unresolved[0].omega));
  EXPECT_FALSE(a.exceeded(scene.system.dt));  // gravity alone bounds no step
}

TEST(StabilityAdvisor, InfoAndTheBlowUpMessageCarryTheAdvice) {
  const auto info = run_cli("info " + shipped_scene("stiff_chain") + " --set simulation.integrator=leapfrog");
  EXPECT_EQ(info.code, 0) << info.output;
  EXPECT_HAS(info.output, "stiffest mode w = 1979.6");
  EXPECT_HAS(info.output, "leapfrog is stable for dt < 0.0010103");
  // dt = 0.05 is 49.5 times the limit: the run stops and says why, from
  // the energy guard at the first diagnostics row...
  const std::string cmd = "run " + shipped_scene("stiff_chain") +
                          " --set simulation.integrator=leapfrog --quiet --overwrite --out " +
                          test::scratch("advisor").string();
  const auto guarded = run_cli(cmd);
  EXPECT_EQ(guarded.code, 5) << guarded.output;
  EXPECT_HAS(guarded.output, "exceeds simulation.max_energy_error");
  EXPECT_HAS(guarded.output, "stability: leapfrog is stable for dt < 0.0010103");
  // ... and, with the guard off, from the non-finite state it reaches.
  const auto run = run_cli(cmd + " --set simulation.max_energy_error=0");
  EXPECT_EQ(run.code, 3) << run.output;
  EXPECT_HAS(run.output, "non-finite");
  EXPECT_HAS(run.output, "stability: leapfrog is stable for dt < 0.0010103");
  EXPECT_HAS(run.output, "the run will blow up");
}

}  // namespace
}  // namespace partix
