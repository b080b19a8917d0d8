// Tolerances that mean what users think: the default absolute tolerance
// scales with the scene, so an orbit in AU and days is integrated as
// accurately as the same orbit in units of 1 (the norm is invariant under
// a change of units), where a fixed atol swamps rtol.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "cli_util.hpp"
#include "partix/io/checkpoint.hpp"
#include "partix/scene/loader.hpp"
#include "resume_util.hpp"
#include "test_util.hpp"

namespace partix {
namespace {

// GM of the Sun in AU^3 / day^2 (Gauss's constant squared).
constexpr double kGmSun = 2.959122082855911e-4;

struct OrbitRun {
  double error;  // |x(10 periods) - x(0)| / a: back at pericentre
  std::uint64_t steps;
};

// An orbit of semi-major axis a (length units) around GM, e = 0.5, ten
// periods with dopri5 at rtol; the first step a fixed fraction of a period
// so both unit systems start alike.
OrbitRun ten_orbits(double a, double gm, double rtol, std::optional<double> atol) {
  const double period = 2.0 * std::numbers::pi * std::sqrt(a * a * a / gm);
  SceneDesc s = test::kepler_scene("dopri5", 1e-3 * period, 0.5);
  s.forces[0] = CentralAttractorDesc{.gm = gm};
  s.generators[0] = OrbitDesc{.semi_major_axis = a, .eccentricity = 0.5, .gm = gm};
  s.system.integrator_options.adaptive.rtol = rtol;
  s.system.integrator_options.adaptive.atol = atol;
  auto sys = build_system(s);
  const Vec3 x0 = test::position(*sys, 0);
  std::uint64_t steps = 0;
  while (sys->time() < 10.0 * period) {
    sys->step_until(10.0 * period);
    ++steps;
  }
  const Vec3 x = test::position(*sys, 0);
  return {std::hypot(x.x - x0.x, x.y - x0.y, x.z - x0.z) / a, steps};
}

TEST(Tolerances, DefaultAtolMakesAccuracyIndependentOfUnits) {
  // Jupiter's orbit size in AU and days, against the same orbit in units
  // where a = GM = 1.
  const OrbitRun unit = ten_orbits(1.0, 1.0, 1e-11, std::nullopt);
  const OrbitRun au = ten_orbits(5.2, kGmSun, 1e-11, std::nullopt);
  EXPECT_LT(unit.error, 1e-7);
  EXPECT_NEAR(au.error / unit.error, 1.0, 0.05) << au.error << " vs " << unit.error;
  EXPECT_NEAR(static_cast<double>(au.steps) / static_cast<double>(unit.steps), 1.0, 0.02);
  // The trap the default removes: a fixed atol of 1e-9 AU/day on velocities
  // of ~0.01 AU/day is a relative 1e-7 and swamps rtol = 1e-11.
  const OrbitRun fixed = ten_orbits(5.2, kGmSun, 1e-11, 1e-9);
  EXPECT_GT(fixed.error, 10.0 * au.error) << fixed.error << " vs " << au.error;
}

TEST(Tolerances, ErrorFollowsRtolWithTheDefault) {
  // Tighter rtol, smaller error, in the ratio a 5th-order method gives
  // (global error ~ rtol: at least 30x per 100x in rtol).
  const OrbitRun loose = ten_orbits(5.2, kGmSun, 1e-7, std::nullopt);
  const OrbitRun tight = ten_orbits(5.2, kGmSun, 1e-9, std::nullopt);
  EXPECT_GT(loose.error / tight.error, 30.0) << loose.error << " " << tight.error;
}

TEST(Tolerances, SceneAtRestGetsAVelocityScaleFromItsAccelerations) {
  // A body dropped from rest: V = sqrt(X max|a|) takes the place of a zero
  // velocity scale; the fall is integrated to the free-fall answer.
  SceneDesc s;
  s.system.dt = 0.01;
  s.system.integrator = "dopri5";
  s.system.integrator_options.adaptive.rtol = 1e-10;
  s.bodies.push_back({.position = {0, 0, 100.0}});
  s.forces.push_back(UniformFieldDesc{.g = {0, 0, -9.81}});
  auto sys = build_system(s);
  while (sys->time() < 2.0) sys->step_until(2.0);
  EXPECT_NEAR(test::position(*sys, 0).z, 100.0 - 0.5 * 9.81 * 4.0, 1e-9);
  EXPECT_NEAR(test::velocity(*sys, 0).z, -9.81 * 2.0, 1e-10);
}

TEST(Tolerances, ResumedRunKeepsTheScalesOfItsStart) {
  // The scales are fixed at the first step (at pericentre, where |v| is
  // largest) and travel in the integrator's state: a run resumed from a
  // checkpoint near apocentre continues bit for bit, where scales taken
  // afresh there would differ by (1 + e) / (1 - e) in velocity.
  SceneDesc s = test::kepler_scene("dopri5", 1e-3, 0.7);
  s.system.integrator_options.adaptive.rtol = 1e-9;
  const double half_period = std::numbers::pi;
  test::expect_resumes_bit_for_bit(s, "tolerances.ckpt.h5", 200, [&](System& sys) {
    while (sys.time() < half_period) sys.step_until(half_period);
  });
}

}  // namespace
}  // namespace partix
