// Extreme cases, each with its expectation: a near-parabolic Kepler orbit,
// particles on top of each other under softened attraction, coordinates
// near 1e15, and a step so large that an explicit method blows up.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

#include "integrator_scenes.hpp"
#include "test_util.hpp"

namespace partix {
namespace {

constexpr double kPeriod = 2.0 * std::numbers::pi;  // a = 1, GM = 1

struct OrbitRun {
  double max_rel_energy = 0.0;    // max |dE/E| over the run
  std::vector<double> per_orbit;  // |dE/E| at the end of each orbit
  StepCounters counters{};
};

// Runs whole orbits, landing each orbit's end exactly (adaptive methods
// take at most the remaining time; fixed-step methods use dt = T / n).
OrbitRun run_orbits(SceneDesc s, int orbits) {
  auto sys = build_system(s);
  const double e0 = sys->diagnostics().energy();
  OrbitRun out;
  const bool adaptive = is_adaptive_integrator(s.system.integrator);
  for (int k = 1; k <= orbits; ++k) {
    const double t_end = k * kPeriod;
    while (sys->time() < t_end * (1 - 1e-15)) {
      if (adaptive) sys->set_dt(std::min(sys->dt(), t_end - sys->time()));
      sys->step();
      out.max_rel_energy = std::max(out.max_rel_energy, std::abs(sys->diagnostics().energy() / e0 - 1.0));
    }
    out.per_orbit.push_back(std::abs(sys->diagnostics().energy() / e0 - 1.0));
  }
  out.counters = sys->counters();
  return out;
}

TEST(Extreme, KeplerNearParabolicAdaptiveKeepsEnergy) {
  // e = 0.99: pericentre 0.01, speed there 14.1, a 2e5 range of time scales.
  for (const char* m : {"dopri5", "doubling"}) {
    SceneDesc s = test::kepler_scene(m, 1e-3, 0.99);
    s.system.integrator_options.adaptive.rtol = 1e-10;
    s.system.integrator_options.adaptive.atol = 1e-12;
    const OrbitRun r = run_orbits(s, 5);
    // Below 1e-6 per orbit: after k orbits, below k * 1e-6, and within
    // the first orbit below 1e-6 at every step.
    for (std::size_t k = 0; k < r.per_orbit.size(); ++k)
      EXPECT_LT(r.per_orbit[k], 1e-6 * static_cast<double>(k + 1)) << m << " orbit " << k + 1;
    EXPECT_LT(r.max_rel_energy, 1e-6 * 5) << m;
    std::printf("%s e=0.99 rtol 1e-10: max |dE/E| %.3g over 5 orbits, %lld steps, %lld rejected\n", m, r.max_rel_energy,
                static_cast<long long>(r.counters.accepted), static_cast<long long>(r.counters.rejected));
  }
}

TEST(Extreme, KeplerNearParabolicDefeatsFixedSteps) {
  // 1000 steps per orbit is ample at e = 0.5 and hopeless at e = 0.99,
  // where the pericentre passage lasts ~1e-3 of the period.
  for (const char* m : {"rk4", "leapfrog"}) {
    const OrbitRun fine = run_orbits(test::kepler_scene(m, kPeriod / 1000, 0.5), 1);
    const OrbitRun bad = run_orbits(test::kepler_scene(m, kPeriod / 1000, 0.99), 1);
    std::printf("%s at T/1000: max |dE/E| %.3g at e = 0.5, %.3g at e = 0.99\n", m, fine.max_rel_energy,
                bad.max_rel_energy);
    EXPECT_LT(fine.max_rel_energy, 1e-3) << m;
    EXPECT_GT(bad.max_rel_energy, 1e-1) << m;  // visibly wrong
  }
}

TEST(Extreme, CoincidentParticlesUnderSoftenedAttractionStayFinite) {
  // Two particles exactly on a softened centre (and on each other): the
  // force and its Jacobian are zero there, not 0/0. Pair gravity is the
  // gravity kernel's test; here it is the softened central attractor.
  for (std::string_view m : integrator_names()) {
    SceneDesc s;
    s.system.integrator = std::string(m);
    s.system.dt = 1e-2;
    s.bodies.push_back({.position = {0, 0, 0}});
    s.bodies.push_back({.position = {0, 0, 0}});
    s.bodies.push_back({.position = {1e-9, 0, 0}, .velocity = {0, 1e-9, 0}});
    s.forces.push_back(CentralAttractorDesc{.gm = 1.0, .softening = 0.05});
    auto sys = build_system(s);
    EXPECT_NO_THROW(for (int k = 0; k < 100; ++k) sys->step()) << m;
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(sys->store().component(Attr::Position, c)[0], 0.0) << m;
      EXPECT_TRUE(std::isfinite(sys->store().component(Attr::Position, c)[2])) << m;
    }
  }
}

// Relative final-position error after one orbit of a Kepler problem scaled
// by `scale` (GM = scale^3 keeps the period 2 pi).
double scaled_orbit_error(const std::string& m, double scale) {
  SceneDesc s;
  s.system.integrator = m;
  s.system.dt = kPeriod / 2000;
  s.system.integrator_options.adaptive = {.rtol = 1e-9, .atol = 0.0};
  const double gm = scale * scale * scale;
  s.forces.push_back(CentralAttractorDesc{.gm = gm});
  s.generators.push_back(OrbitDesc{.semi_major_axis = scale, .eccentricity = 0.5, .gm = gm});
  auto sys = build_system(s);
  run_orbits(s, 0);
  while (sys->time() < kPeriod * (1 - 1e-15)) {
    if (is_adaptive_integrator(m)) sys->set_dt(std::min(sys->dt(), kPeriod - sys->time()));
    sys->step();
  }
  const double x = sys->store().component(Attr::Position, 0)[0], y = sys->store().component(Attr::Position, 1)[0];
  return std::hypot(x - 0.5 * scale, y) / scale;  // back at pericentre a(1 - e)
}

TEST(Extreme, PositionsNearOneE15KeepTheirRelativePrecision) {
  // The dynamics are scale-free: an orbit of size 1e15 must be as accurate,
  // relative to its size, as one of size 1 (no absolute floor, no NaN).
  for (const char* m : {"leapfrog", "rk4", "dopri5", "yoshida4"}) {
    const double small = scaled_orbit_error(m, 1.0), big = scaled_orbit_error(m, 1e15);
    EXPECT_TRUE(std::isfinite(big)) << m;
    EXPECT_NEAR(big, small, 1e-3 * small + 1e-13) << m;
  }
}

TEST(Extreme, ExplicitBlowUpStopsWithTheNonFiniteDiagnostic) {
  // Forward Euler on the stiff chain at h = 0.01 (h w_max = 19.8) grows by
  // ~20 per step and overflows: the run must stop with the diagnostic.
  auto sys = build_system(test::stiff_chain_scene("euler", 0.01));
  try {
    for (int k = 0; k < 10000; ++k) sys->step();
    FAIL() << "expected NonFiniteError";
  } catch (const NonFiniteError& e) {
    EXPECT_GT(e.step, 10);
    EXPECT_LT(e.step, 1000);
    EXPECT_TRUE(e.attribute == "position" || e.attribute == "velocity");
  }
}

TEST(Extreme, ExplicitBlowUpInTheProgramKeepsOnlyFiniteOutput) {
  namespace fs = std::filesystem;
  const fs::path out = fs::temp_directory_path() / ("partix_extreme_" + std::to_string(::getpid()));
  fs::remove_all(out);
  const std::string cmd = std::string(PARTIX_EXE) + " run " + PARTIX_SCENES +
                          "/stiff_chain.toml --set simulation.integrator=euler --set simulation.max_energy_error=0 "
                          "--dt 0.01 --steps 5000 --quiet --out " +
                          out.string() + " > " + out.string() + ".log 2>&1";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 3);
  std::ifstream log(out.string() + ".log");
  std::stringstream msg;
  msg << log.rdbuf();
  EXPECT_NE(msg.str().find("non-finite state at step"), std::string::npos) << msg.str();
  std::ifstream diag(out / "diagnostics.csv");
  std::string line;
  std::getline(diag, line);  // header
  int rows = 0;
  while (std::getline(diag, line)) {
    ++rows;
    EXPECT_EQ(line.find("nan"), std::string::npos) << line;
    EXPECT_EQ(line.find("inf"), std::string::npos) << line;
  }
  EXPECT_GT(rows, 10);
  fs::remove_all(out);
  fs::remove(out.string() + ".log");
}

}  // namespace
}  // namespace partix
