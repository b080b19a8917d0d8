// The Wisdom-Holman map (wh): its Kepler drift against Kepler's equation
// on ellipses and hyperbolas, exactness for one body about a fixed mass,
// the outer Solar System (bounded energy over a million days, second order,
// far below leapfrog at the same step, symplectic correctors), a resume
// from a checkpoint bit for bit, and its scene key.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <vector>

#include "cli_util.hpp"
#include "integrate/kepler_drift.hpp"
#include "partix/io/checkpoint.hpp"
#include "partix/scene/loader.hpp"
#include "resume_util.hpp"
#include "test_util.hpp"

namespace partix {
namespace {

constexpr double kPi = std::numbers::pi;

// Position and velocity at time t after pericentre on the orbit of
// semi-major axis a (negative for a hyperbola) and eccentricity e about
// GM = 1, from the eccentric (hyperbolic) anomaly solved by bisection in
// long double: independent of the universal-variable solver.
struct Kepler2D {
  double x, y, vx, vy;
};
Kepler2D kepler_at(double a, double e, double t) {
  using L = long double;
  const L A = std::abs(static_cast<L>(a)), E = e, T = t;
  const L n = 1.0L / std::sqrt(A * A * A);
  const bool bound = e < 1.0;
  auto mean = [&](L u) { return bound ? u - E * std::sin(u) : E * std::sinh(u) - u; };
  L lo = -1.0L, hi = 1.0L;
  while (mean(lo) > n * T) lo *= 2.0L;
  while (mean(hi) < n * T) hi *= 2.0L;
  for (int k = 0; k < 200; ++k) {
    const L mid = 0.5L * (lo + hi);
    (mean(mid) < n * T ? lo : hi) = mid;
  }
  const L u = 0.5L * (lo + hi);
  if (bound) {
    const L r = A * (1.0L - E * std::cos(u)), b = A * std::sqrt(1.0L - E * E);
    const L du = n * A / r;  // dE/dt
    return {static_cast<double>(A * (std::cos(u) - E)), static_cast<double>(b * std::sin(u)),
            static_cast<double>(-A * std::sin(u) * du), static_cast<double>(b * std::cos(u) * du)};
  }
  const L r = A * (E * std::cosh(u) - 1.0L), b = A * std::sqrt(E * E - 1.0L);
  const L du = n * A / r;
  return {static_cast<double>(A * (E - std::cosh(u))), static_cast<double>(b * std::sinh(u)),
          static_cast<double>(-A * std::sinh(u) * du), static_cast<double>(b * std::cosh(u) * du)};
}

double drift_error(double a, double e, double t) {
  const Kepler2D p0 = kepler_at(a, e, 0.0), p1 = kepler_at(a, e, t);
  std::array<double, 3> r{p0.x, p0.y, 0.0}, v{p0.vx, p0.vy, 0.0};
  detail::kepler_drift(1.0, t, r, v);
  const double scale = std::hypot(p1.x, p1.y);
  return std::hypot(r[0] - p1.x, r[1] - p1.y, r[2]) / scale;
}

TEST(KeplerDrift, MatchesKeplersEquationOnEllipsesAndHyperbolas) {
  for (double e : {0.0, 0.3, 0.9, 0.99, 0.999})
    for (double t : {1e-3, 0.1, 1.0, 3.0, 7.0, 100.0, -2.5})
      EXPECT_LT(drift_error(1.0, e, t), 1e-12 / (1.0 - e) * (1.0 + std::abs(t) / 10.0)) << "e " << e << " t " << t;
  for (double e : {1.01, 1.5, 5.0})
    for (double t : {1e-2, 0.5, 5.0, 50.0, -3.0}) EXPECT_LT(drift_error(-1.0, e, t), 1e-12) << "e " << e << " t " << t;
}

TEST(KeplerDrift, ClosesTheOrbitAfterManyShortDrifts) {
  // Ten orbits of e = 0.99 in 1000 drifts. Each drift keeps the energy to
  // ~1e-14 (it is v^2/2 - 1/r = 99.5 - 100 at pericentre, a cancellation),
  // and an energy error dE shifts the period by 1.5 dE, which the
  // pericentre speed of 14 turns into a position error: ~1e-9 after ten
  // orbits, rounding-limited (1e-9 to 5e-9 as the start's last bits vary).
  // REBOUND 5.0.0's WHFast solver leaves 8.3e-9 on this orbit in 200.
  std::array<double, 3> r{0.01, 0.0, 0.0}, v{0.0, std::sqrt(1.99 / 0.01), 0.0};
  for (int k = 0; k < 1000; ++k) detail::kepler_drift(1.0, 20.0 * kPi / 1000.0, r, v);
  EXPECT_LT(std::hypot(r[0] - 0.01, r[1], r[2]), 1e-8);
  // The energy: at most the rounding of every drift adding up, 1000 x
  // 200 eps (measured 7e-12 to 1.2e-11 as the solver's arithmetic varies).
  const double energy = 0.5 * (v[0] * v[0] + v[1] * v[1]) - 1.0 / std::hypot(r[0], r[1]);
  EXPECT_LT(std::abs(energy / -0.5 - 1.0), 1000 * 200 * std::numeric_limits<double>::epsilon());
}

TEST(WisdomHolman, ExactForOneBodyAboutAFixedMass) {
  // No interaction: the map is the Kepler drift, at any step; what is left
  // is the drift's rounding (3e-12 to 2e-10 here as the last bits of the
  // solver's arithmetic change: the period turns energy rounding into phase).
  auto sys = build_system(test::kepler_scene("wh", 2.0 * kPi / 7.0, 0.9));
  for (int k = 0; k < 70; ++k) sys->step();
  const Vec3 x = test::position(*sys, 0);
  EXPECT_LT(std::hypot(x.x - 0.1, x.y, x.z), 1e-9);
  EXPECT_TRUE(sys->warnings().empty());
}

TEST(WisdomHolman, WarnsWithoutAKeplerPart) {
  auto sys = build_system(test::oscillator_scene("wh", 0.1));
  ASSERT_EQ(sys->warnings().size(), 1u);
  EXPECT_NE(sys->warnings()[0].find("leapfrog"), std::string::npos);
}

SceneDesc outer_solar_system(const std::string& integrator, double dt, int corrector = 0) {
  SceneDesc s = load_scene(test::shipped_scene("outer_solar_system"));
  s.system.integrator = integrator;
  s.system.dt = dt;
  s.system.integrator_options.wh.corrector = corrector;
  return s;
}

// Largest |E/E0 - 1| over [0, T], sampled every `every` steps, and over its
// first and second halves.
struct EnergyTrack {
  double max = 0.0, first_half = 0.0, second_half = 0.0;
};
EnergyTrack track_energy(System& sys, double T, int every) {
  const double e0 = sys.diagnostics().energy();
  EnergyTrack out;
  for (std::int64_t k = 1; sys.time() < T; ++k) {
    sys.step();
    if (k % every) continue;
    const double de = std::abs(sys.diagnostics().energy() / e0 - 1.0);
    double& half = sys.time() < 0.5 * T ? out.first_half : out.second_half;
    half = std::max(half, de);
    out.max = std::max(out.max, de);
  }
  return out;
}

TEST(WisdomHolman, OuterSolarSystemEnergyBoundedOverAMillionDays) {
  auto sys = build_system(outer_solar_system("wh", 10.0));
  const EnergyTrack e = track_energy(*sys, 1e6, 50);
  EXPECT_LT(e.max, 1e-8);
  // Bounded: no secular growth from the first half to the second.
  EXPECT_LT(e.second_half, 1.5 * e.first_half) << e.first_half << " " << e.second_half;
}

// Largest distance of any body at T from the reference (ias15 at epsilon
// 1e-11, good to ~1e-12 AU here).
double oss_error(const std::string& method, double dt, double T, int corrector = 0) {
  static std::map<double, std::vector<Vec3>> references;
  std::vector<Vec3>& ref = references[T];
  if (ref.empty()) {
    SceneDesc s = outer_solar_system("ias15", 100.0);
    s.system.integrator_options.ias15.epsilon = 1e-11;
    auto r = build_system(s);
    while (r->time() < T) r->step_until(T);
    for (std::size_t i = 0; i < 6; ++i) ref.push_back(test::position(*r, i));
  }
  auto sys = build_system(outer_solar_system(method, dt, corrector));
  const auto steps = std::llround(T / dt);
  for (long long k = 0; k < steps; ++k) sys->step();
  double err = 0.0;
  for (std::size_t i = 0; i < 6; ++i) {
    const Vec3 x = test::position(*sys, i);
    err = std::max(err, std::hypot(x.x - ref[i].x, x.y - ref[i].y, x.z - ref[i].z));
  }
  return err;
}

TEST(WisdomHolman, SecondOrderAndFarBelowLeapfrogAtTheSameStep) {
  const double T = 2e4;
  const double wh20 = oss_error("wh", 20.0, T), wh10 = oss_error("wh", 10.0, T);
  const double leap10 = oss_error("leapfrog", 10.0, T);
  EXPECT_NEAR(wh20 / wh10, 4.0, 1.0) << wh20 << " " << wh10;
  // The planets' pull on one another is ~1e-3 of the Sun's.
  EXPECT_LT(wh10, leap10 / 300.0) << wh10 << " " << leap10;
}

TEST(WisdomHolman, CorrectorsRemoveTheFirstOrderError) {
  auto max_de = [](int corrector) {
    auto sys = build_system(outer_solar_system("wh", 20.0, corrector));
    return track_energy(*sys, 1e5, 10).max;
  };
  const double plain = max_de(0);
  for (int c : {3, 5, 7, 11, 17}) EXPECT_LT(max_de(c), plain / 100.0) << "corrector " << c;
  // The position error falls as well.
  EXPECT_LT(oss_error("wh", 20.0, 2e4, 11), oss_error("wh", 20.0, 2e4) / 10.0);
}

TEST(WisdomHolman, ResumesFromACheckpointBitForBit) {
  const SceneDesc s = outer_solar_system("wh", 10.0, 11);
  test::expect_resumes_bit_for_bit(s, "wh.ckpt.h5");
}

TEST(WisdomHolman, SceneKeyIsChecked) {
  EXPECT_THROW(parse_scene("[simulation]\nintegrator = \"wh\"\n[simulation.wh]\ncorrector = 4\n", "s.toml"),
               SceneError);
  EXPECT_THROW(parse_scene("[simulation]\n[simulation.wh]\ncorrectors = 3\n", "s.toml"), SceneError);
  const SceneDesc s = parse_scene("[simulation]\n[simulation.wh]\ncorrector = 11\n", "s.toml");
  EXPECT_EQ(s.system.integrator_options.wh.corrector, 11);
  SceneDesc bad = outer_solar_system("wh", 10.0);
  bad.system.integrator_options.wh.corrector = 2;
  EXPECT_THROW(build_system(bad), std::invalid_argument);
}

}  // namespace
}  // namespace partix
