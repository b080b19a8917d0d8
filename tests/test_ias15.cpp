// The Gauss-Radau integrator (ias15): its nodes, machine-precision energy
// on eccentric Kepler orbits (e = 0.9 and 0.99) over many orbits with
// rounding-limited growth, its error falling with epsilon, and a resume
// from a checkpoint that continues bit for bit.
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

constexpr double kPi = std::numbers::pi;

double legendre(int n, double x) {
  double p0 = 1.0, p1 = x;
  if (n == 0) return p0;
  for (int k = 2; k <= n; ++k) {
    const double p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
    p0 = p1;
    p1 = p2;
  }
  return p1;
}

TEST(Ias15, NodesAreTheGaussRadauPoints) {
  // The stability probe and the step both use them; here they are checked
  // against their definition: (P_7 + P_8)(2h - 1) = 0.
  const double h[] = {0.0562625605369221464656521910318, 0.180240691736892364987579942780,
                      0.352624717113169637373907769648,  0.547153626330555383001448554766,
                      0.734210177215410531523210605558,  0.885320946839095768090359771030,
                      0.977520613561287501891174488626};
  for (double x : h) EXPECT_NEAR(legendre(7, 2 * x - 1) + legendre(8, 2 * x - 1), 0.0, 1e-14) << x;
}

struct KeplerRun {
  double energy_error;  // |E - E0| / |E0| at the end
  double max_error;     // over the run, sampled once per orbit
  std::int64_t steps;
};

KeplerRun kepler(double e, int orbits, double epsilon = 1e-9) {
  SceneDesc s = test::kepler_scene("ias15", 1e-3, e);
  s.system.integrator_options.ias15.epsilon = epsilon;
  auto sys = build_system(s);
  const double e0 = sys->diagnostics().energy();
  KeplerRun r{0.0, 0.0, 0};
  for (int k = 1; k <= orbits; ++k) {
    // At apocentre, where K + |U| is about |E|: at pericentre the energy's
    // own rounding is (K + |U|) / |E| = (1 + e) / (1 - e) times larger
    // (200 for e = 0.99) and would hide the integration error.
    const double t = 2.0 * kPi * k - kPi;
    while (sys->time() < t) {
      sys->step_until(t);
      ++r.steps;
    }
    r.max_error = std::max(r.max_error, std::abs(sys->diagnostics().energy() - e0) / std::abs(e0));
  }
  r.energy_error = std::abs(sys->diagnostics().energy() - e0) / std::abs(e0);
  return r;
}

TEST(Ias15, MachinePrecisionEnergyOnKeplerE09Over100Orbits) {
  const KeplerRun r = kepler(0.9, 100);
  EXPECT_LT(r.max_error, 1e-13) << r.max_error;
}

TEST(Ias15, RoundingLimitedOnKeplerE099) {
  // At e = 0.99 each pericentre passage is where rounding enters: v_p^2 =
  // (1 + e) / (1 - e) = 199 times |2E|, so a rounding of v there is 199 eps
  // of the energy. Over 100 passages a random walk of those reaches about
  // 199 eps sqrt(100) = 4.4e-13; a truncation error would grow with each
  // passage instead (linearly), and fall with epsilon.
  const KeplerRun ten = kepler(0.99, 10), hundred = kepler(0.99, 100);
  EXPECT_LT(hundred.max_error, 199.0 * 2.2e-16 * 10.0) << hundred.max_error;
  EXPECT_LT(hundred.max_error, 6.0 * ten.max_error) << hundred.max_error << " vs " << ten.max_error;
}

TEST(Ias15, EnergyErrorGrowsAsRoundingDoes) {
  // Brouwer's law: rounding errors random-walk, so the error after 2000
  // orbits is about sqrt(20) times that after 100, not 20 times (a
  // systematic error per step). Bounds: well below the linear growth
  // from the 100-orbit level, and within machine precision.
  const KeplerRun long_run = kepler(0.5, 2000);
  EXPECT_LT(long_run.max_error, 2e-13) << long_run.max_error;
  const KeplerRun short_run = kepler(0.5, 100);
  EXPECT_LT(long_run.max_error, 20.0 * std::max(short_run.max_error, 1e-16) * 0.6)
      << long_run.max_error << " vs " << short_run.max_error;
}

TEST(Ias15, ErrorFallsWithEpsilon) {
  // Position error after 10 orbits of e = 0.9 against the start (the orbit
  // closes): each factor 1e-2 in epsilon buys accuracy until rounding.
  auto closure = [](double epsilon) {
    SceneDesc s = test::kepler_scene("ias15", 1e-3, 0.9);
    s.system.integrator_options.ias15.epsilon = epsilon;
    auto sys = build_system(s);
    const Vec3 x0 = test::position(*sys, 0);
    while (sys->time() < 20.0 * kPi) sys->step_until(20.0 * kPi);
    const Vec3 x = test::position(*sys, 0);
    return std::hypot(x.x - x0.x, x.y - x0.y, x.z - x0.z);
  };
  const double e2 = closure(1e-2), e4 = closure(1e-4), e6 = closure(1e-6);
  EXPECT_GT(e2, 10.0 * e4) << e2 << " " << e4;
  EXPECT_GT(e4, 10.0 * e6) << e4 << " " << e6;
}

TEST(Ias15, ResumesFromACheckpointBitForBit) {
  SceneDesc s = test::kepler_scene("ias15", 1e-3, 0.7);
  test::expect_resumes_bit_for_bit(s, "ias15.ckpt.h5");
}

TEST(Ias15, SceneKeyIsChecked) {
  EXPECT_THROW(parse_scene("[simulation]\nintegrator = \"ias15\"\n[simulation.ias15]\nepsilon = 0\n", "s.toml"),
               SceneError);
  // Below the rounding floor (the step would collapse): refused, from a
  // scene and from C++.
  EXPECT_THROW(parse_scene("[simulation]\n[simulation.ias15]\nepsilon = 1e-13\n", "s.toml"), SceneError);
  SceneDesc low = test::kepler_scene("ias15", 1e-3, 0.5);
  low.system.integrator_options.ias15.epsilon = 1e-13;
  EXPECT_THROW(build_system(low), std::invalid_argument);
  EXPECT_THROW(parse_scene("[simulation]\n[simulation.ias15]\ntolerance = 1e-9\n", "s.toml"), SceneError);
  const SceneDesc s = parse_scene("[simulation]\n[simulation.ias15]\nepsilon = 1e-6\n", "s.toml");
  EXPECT_EQ(s.system.integrator_options.ias15.epsilon, 1e-6);
}

}  // namespace
}  // namespace partix
