// The optimised splitting methods (McLachlan's SB3A, Blanes & Moan's
// order-6 SRKN): their orders on an eccentric Kepler orbit against
// Kepler's equation, bounded energy error over many orbits (symplectic),
// and the point of their coefficients: less error than the Yoshida
// composition for the same number of force evaluations.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "partix/integrate/splitting.hpp"
#include "test_util.hpp"

namespace partix {
namespace {

constexpr double kPi = std::numbers::pi;

// Position error after one orbit of e = 0.5 in n steps.
double orbit_error(const std::string& method, int n) {
  auto sys = build_system(test::kepler_scene(method, 2.0 * kPi / n, 0.5));
  for (int k = 0; k < n; ++k) sys->step();
  const Vec3 x = test::position(*sys, 0), r = test::kepler_position(0.5, sys->time());
  return std::hypot(x.x - r.x, x.y - r.y, x.z - r.z);
}

double order_between(const std::string& method, int n) {
  return std::log2(orbit_error(method, n) / orbit_error(method, 2 * n));
}

TEST(Splitting, Sb3aIsFourthOrderOnAnEccentricOrbit) {
  EXPECT_NEAR(order_between("sb3a", 200), 4.0, 0.2);
  EXPECT_NEAR(order_between("sb3a", 400), 4.0, 0.2);
}

TEST(Splitting, BlanesMoanIsSixthOrderOnAnEccentricOrbit) {
  // Errors 1.6e-7, 2.9e-9, 4.7e-11 at 50, 100, 200 steps per orbit; at
  // 400 (5.8e-13) rounding starts to show.
  EXPECT_NEAR(order_between("blanes-moan6", 50), 6.0, 0.3);
  EXPECT_NEAR(order_between("blanes-moan6", 100), 6.0, 0.3);
}

TEST(Splitting, EnergyErrorIsBoundedOverManyOrbits) {
  for (const char* method : {"sb3a", "blanes-moan6"}) {
    auto sys = build_system(test::kepler_scene(method, 2.0 * kPi / 100, 0.5));
    const double e0 = sys->diagnostics().energy();
    double early = 0.0, late = 0.0;
    for (int orbit = 0; orbit < 300; ++orbit)
      for (int k = 0; k < 100; ++k) {
        sys->step();
        const double rel = std::abs(sys->diagnostics().energy() - e0) / std::abs(e0);
        if (orbit < 10) early = std::max(early, rel);
        if (orbit >= 290) late = std::max(late, rel);
      }
    EXPECT_GT(early, 0.0) << method;
    EXPECT_LT(late, 1.5 * early) << method;  // a secular drift would grow it 30-fold
  }
}

TEST(Splitting, LessErrorThanYoshidaForTheSameWork) {
  // Same evaluations per orbit: yoshida4 3 per step, sb3a 5, blanes-moan6 11.
  const int evaluations = 3300;
  const double yoshida = orbit_error("yoshida4", evaluations / 3);
  const double sb3a = orbit_error("sb3a", evaluations / 5);
  const double bm6 = orbit_error("blanes-moan6", evaluations / 11);
  EXPECT_LT(sb3a, 0.2 * yoshida) << sb3a << " vs " << yoshida;
  EXPECT_LT(bm6, 0.1 * yoshida) << bm6 << " vs " << yoshida;
}

TEST(Splitting, SchemesAreConsistentAndSymmetric) {
  for (const SplittingScheme& s : {mclachlan_sb3a(), blanes_moan6()}) {
    double a = 0.0, b = 0.0;
    for (double x : s.drifts) a += x;
    for (double x : s.kicks) b += x;
    EXPECT_NEAR(a, 1.0, 1e-15) << s.name;
    EXPECT_NEAR(b, 1.0, 1e-15) << s.name;
    for (std::size_t k = 0; k < s.drifts.size(); ++k)
      EXPECT_EQ(s.drifts[k], s.drifts[s.drifts.size() - 1 - k]) << s.name;
    for (std::size_t k = 0; k < s.kicks.size(); ++k) EXPECT_EQ(s.kicks[k], s.kicks[s.kicks.size() - 1 - k]) << s.name;
  }
  EXPECT_THROW(
      SplittingMethod({.name = "bad", .doc = "", .order = 2, .kick_first = true, .drifts = {1.0}, .kicks = {1.0}}),
      std::invalid_argument);
}

}  // namespace
}  // namespace partix
