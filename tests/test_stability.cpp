// The stability suite: each method bounded just below its theoretical
// stability limit and growing just above it, on the scalar test equation,
// a fast undamped oscillator and the stiff chain. Thresholds are the
// theory's, not tuned to pass.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "integrator_scenes.hpp"

namespace partix {
namespace {

// Steps the system and returns max |v_x| / |v_x(0)| of body 0 over the run,
// or infinity if the state turned non-finite (which is growth).
double decay_growth(const std::string& method, double hk, int steps) {
  const double k = 1.0;
  auto sys = build_system(test::decay_scene(method, k, hk / k));
  double peak = 0.0;
  try {
    for (int n = 0; n < steps; ++n) {
      sys->step();
      peak = std::max(peak, std::abs(sys->store().component(Attr::Velocity, 0)[0]));
    }
  } catch (const NonFiniteError&) {
    return INFINITY;
  }
  return peak;
}

struct Limit {
  const char* method;
  double hk;  // the stability boundary on the negative real axis
};

class RealAxis : public ::testing::TestWithParam<Limit> {};

TEST_P(RealAxis, BoundedBelowGrowingAbove) {
  const Limit c = GetParam();
  EXPECT_LE(decay_growth(c.method, 0.99 * c.hk, 2000), 1.0) << c.method;
  EXPECT_GT(decay_growth(c.method, 1.01 * c.hk, 2000), 1e3) << c.method;
}

INSTANTIATE_TEST_SUITE_P(Stability, RealAxis,
                         ::testing::Values(Limit{"euler", 2.0}, Limit{"midpoint", 2.0}, Limit{"rk4", 2.785294}));

TEST(Stability, BackwardEulerBoundedAtEveryStepOnTheRealAxis) {
  // v_{n+1} = v_n / (1 + hk), since linear drag's Jacobian is exact. The
  // step forms v0 + dv with dv ~ -v0, which cancels: the relative round-off
  // is ~ eps * hk per step, hence the tolerance's (1 + hk) factor.
  for (double hk : {0.5, 1.0, 10.0, 1e2, 1e3, 1e4, 1e5, 1e6}) {
    auto sys = build_system(test::decay_scene("backward-euler", 1.0, hk));
    for (int n = 1; n <= 20; ++n) {
      sys->step();
      const double v = sys->store().component(Attr::Velocity, 0)[0];
      const double exact = std::pow(1.0 + hk, -n);
      EXPECT_GE(v, 0.0) << "h*k = " << hk;
      EXPECT_LE(v, 1.0) << "h*k = " << hk;
      EXPECT_NEAR(v, exact, 1e-15 * (1.0 + hk) * n * exact) << "h*k = " << hk << ", step " << n;
    }
  }
}

// Largest |x| of the oscillating body over the run (infinity on
// non-finite state).
double oscillator_peak(const std::string& method, double hw, int steps) {
  const double w = 1000.0;
  auto sys = build_system(test::fast_oscillator_scene(method, w, hw / w));
  double peak = 0.0;
  try {
    for (int n = 0; n < steps; ++n) {
      sys->step();
      peak = std::max(peak, std::abs(sys->store().component(Attr::Position, 0)[1]));
    }
  } catch (const NonFiniteError&) {
    return INFINITY;
  }
  return peak;
}

class ImaginaryAxis : public ::testing::TestWithParam<Limit> {};

TEST_P(ImaginaryAxis, BoundedBelowGrowingAbove) {
  const Limit c = GetParam();
  // Below the limit the symplectic methods conserve a modified energy that
  // bounds |x| by 1/sqrt(1 - (hw/2)^2) ~ 7 at hw = 1.98; RK4 decays.
  EXPECT_LE(oscillator_peak(c.method, 0.99 * c.hk, 10000), 10.0) << c.method;
  EXPECT_GT(oscillator_peak(c.method, 1.01 * c.hk, 2000), 1e6) << c.method;
}

INSTANTIATE_TEST_SUITE_P(Stability, ImaginaryAxis,
                         ::testing::Values(Limit{"semi-implicit-euler", 2.0}, Limit{"leapfrog", 2.0},
                                           Limit{"rk4", 2.0 * std::numbers::sqrt2}),
                         [](const auto& p) {
                           std::string n = p.param.method;
                           for (char& ch : n)
                             if (ch == '-') ch = '_';
                           return n;
                         });

TEST(Stability, ForwardEulerAmplitudeGrowsByTheExactFactor) {
  // |(x, v/w)| grows by sqrt(1 + (hw)^2) every step, exactly.
  const double w = 1000.0, hw = 0.1;
  const int steps = 100;
  auto sys = build_system(test::fast_oscillator_scene("euler", w, hw / w));
  for (int n = 0; n < steps; ++n) sys->step();
  const double x = sys->store().component(Attr::Position, 0)[1], v = sys->store().component(Attr::Velocity, 0)[1];
  const double expected = std::pow(1.0 + hw * hw, steps / 2.0);
  EXPECT_NEAR(std::hypot(x, v / w) / expected, 1.0, 1e-6);
}

TEST(Stability, BackwardEulerEnergyShrinksByTheExactFactor) {
  // E_{n+1} = E_n / (1 + (hw)^2): backward Euler on a linear oscillator.
  const double w = 1000.0;
  for (double hw : {0.1, 0.5, 2.0, 10.0}) {
    auto sys = build_system(test::fast_oscillator_scene("backward-euler", w, hw / w));
    double e = sys->diagnostics().energy();
    for (int n = 0; n < 10; ++n) {
      sys->step();
      const double e1 = sys->diagnostics().energy();
      EXPECT_NEAR(e1 / e * (1.0 + hw * hw), 1.0, 1e-4) << "h*w = " << hw << ", step " << n;
      e = e1;
    }
  }
}

TEST(Stability, StiffChainLimitIsTwoOverOmegaMax) {
  const double h_crit = 2.0 / test::chain_omega(test::kChainMasses);
  EXPECT_NEAR(h_crit, 1.010283e-3, 1e-9);
  auto peak = [&](double h, int steps) {
    auto sys = build_system(test::stiff_chain_scene("leapfrog", h));
    double p = 0.0;
    try {
      for (int n = 0; n < steps; ++n) {
        sys->step();
        p = std::max(p, test::chain_displacement(sys->store()));
      }
    } catch (const NonFiniteError&) {
      return double(INFINITY);
    }
    return p;
  };
  // Initial displacement 1e-3: bounded means within a few times that over
  // 20,000 steps (about 3,000 periods of the fastest mode).
  EXPECT_LE(peak(0.99 * h_crit, 20000), 1e-2);
  EXPECT_GT(peak(1.01 * h_crit, 2000), 1.0);
}

TEST(Stability, StiffChainBackwardEulerStableAtFiftyTimesTheLimit) {
  auto sys = build_system(test::stiff_chain_scene("backward-euler", 0.05));
  double e = sys->diagnostics().energy();
  for (int n = 0; n < 200; ++n) {
    sys->step();
    const double e1 = sys->diagnostics().energy();
    // Backward Euler dissipates every mode: energy never rises (round-off aside).
    EXPECT_LE(e1, e * (1.0 + 1e-12) + 1e-300);
    e = e1;
  }
  EXPECT_LT(test::chain_displacement(sys->store()), 1e-3);
}

}  // namespace
}  // namespace partix
