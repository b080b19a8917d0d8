#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "test_util.hpp"

namespace partix {
namespace {

// Global error at T of the unit oscillator x'' = -x, x(0) = 1, v(0) = 0.
double oscillator_error(const std::string& method, int steps, double T) {
  auto sys = build_system(test::oscillator_scene(method, T / steps));
  for (int k = 0; k < steps; ++k) sys->step();
  const ParticleStore& s = sys->store();
  const double x = s.component(Attr::Position, 0)[1], v = s.component(Attr::Velocity, 0)[1];
  return std::hypot(x - std::cos(T), v + std::sin(T));
}

// Least-squares slope of log(error) against log(dt), over steps where the
// error is truncation, not rounding: 100 to 1600 steps over T = 5 for
// orders up to 4; 5 to 80 for order 6 (blanes-moan6: 4.8e-7 down to
// 2.8e-14; at 160 steps it is at rounding, 1.5e-15).
double observed_order(const std::string& method, int order) {
  const double T = 5.0;
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const int first = order >= 6 ? 5 : 100;
  const int counts[] = {first, 2 * first, 4 * first, 8 * first, 16 * first};
  for (int n : counts) {
    const double lx = std::log(T / n), ly = std::log(oscillator_error(method, n, T));
    sx += lx, sy += ly, sxx += lx * lx, sxy += lx * ly;
  }
  const double m = std::size(counts);
  return (m * sxy - sx * sy) / (m * sxx - sx * sx);
}

// Every registered method that takes the step it is given (fixed-step and
// implicit), from the registry: a new method is measured without a line
// here. Adaptive methods choose their own steps (test_adaptive.cpp).
std::vector<std::string> fixed_step_methods() {
  std::vector<std::string> out;
  for (const IntegratorPlugin& p : registry().integrators.all())
    if (p.family != IntegratorFamily::Adaptive) out.push_back(p.doc.name);
  return out;
}

class ConvergenceOrder : public ::testing::TestWithParam<std::string> {};

TEST_P(ConvergenceOrder, MatchesTheRegisteredOrder) {
  const IntegratorPlugin* p = registry().integrators.find(GetParam());
  ASSERT_NE(p, nullptr);
  EXPECT_NEAR(observed_order(GetParam(), p->order), p->order, 0.15) << GetParam();
  EXPECT_EQ(make_integrator(GetParam())->order(), p->order);
}

INSTANTIATE_TEST_SUITE_P(Registered, ConvergenceOrder, ::testing::ValuesIn(fixed_step_methods()),
                         [](const auto& param_info) {
                           std::string n = param_info.param;
                           for (char& ch : n)
                             if (ch == '-') ch = '_';
                           return n;
                         });

TEST(Integrators, EveryFamilyIsRegistered) {
  // The list above is not empty by accident: the built-ins are there.
  const std::vector<std::string> m = fixed_step_methods();
  for (const char* name : {"euler", "semi-implicit-euler", "midpoint", "rk4", "leapfrog", "yoshida4", "backward-euler"})
    EXPECT_NE(std::find(m.begin(), m.end(), name), m.end()) << name;
}

TEST(Integrators, EveryNameIsConstructible) {
  for (std::string_view n : integrator_names()) {
    auto m = make_integrator(n);
    ASSERT_TRUE(m) << n;
    EXPECT_EQ(m->name(), n);
    EXPECT_FALSE(m->doc().empty());
  }
  EXPECT_EQ(make_integrator("no-such-method"), nullptr);
}

struct EnergyTrace {
  double max_early = 0.0;  // max |dE/E| over the first 10 orbits
  double max_late = 0.0;   // ... over the last 10
  double max_all = 0.0;
  double final_rel = 0.0;  // signed (E_end - E0) / |E0|
};

EnergyTrace kepler_energy(const std::string& method, int steps_per_orbit, int orbits) {
  const double period = 2.0 * std::numbers::pi;
  auto sys = build_system(test::kepler_scene(method, period / steps_per_orbit, 0.5));
  const double e0 = sys->diagnostics().energy();
  EnergyTrace tr;
  for (int orbit = 0; orbit < orbits; ++orbit)
    for (int k = 0; k < steps_per_orbit; ++k) {
      sys->step();
      if (k % 10) continue;
      const double rel = std::abs(sys->diagnostics().energy() - e0) / std::abs(e0);
      tr.max_all = std::max(tr.max_all, rel);
      if (orbit < 10) tr.max_early = std::max(tr.max_early, rel);
      if (orbit >= orbits - 10) tr.max_late = std::max(tr.max_late, rel);
    }
  tr.final_rel = (sys->diagnostics().energy() - e0) / std::abs(e0);
  return tr;
}

TEST(Integrators, LeapfrogKeplerEnergyErrorIsBoundedOver100Orbits) {
  const EnergyTrace tr = kepler_energy("leapfrog", 1000, 100);
  EXPECT_LT(tr.max_all, 1e-3);
  // Bounded, not drifting: the late error envelope is no larger than the
  // early one (a secular drift would grow it tenfold over 100 orbits).
  EXPECT_LT(tr.max_late, 1.5 * tr.max_early);
}

TEST(Integrators, ForwardEulerKeplerEnergyGrows) {
  const EnergyTrace tr = kepler_energy("euler", 1000, 10);
  EXPECT_GT(tr.final_rel, 0.05);  // the orbit gains energy and spirals out
  const EnergyTrace lf = kepler_energy("leapfrog", 1000, 10);
  EXPECT_GT(tr.max_all, 100 * lf.max_all);
}

}  // namespace
}  // namespace partix
