// Position Based Fluids against what a liquid does: the SPH kernels'
// normalisation, a hydrostatic column that stays incompressible and
// settles, convergence in the iterations, the dam break of Martin & Moyce
// (1952), a double dam break that stays finite and inside its tank, and
// vorticity confinement keeping a vortex alive.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "partix/partix_scene.hpp"
#include "test_util.hpp"

namespace partix {
namespace {

using test::kReduced;

constexpr double kG = 9.81;

// A column of water at rest in a closed-bottom tank: 10 x 10 x 25
// particles at 4 mm (h = 8 mm), SI units.
SceneDesc column_scene(int iterations) {
  SceneDesc s;
  s.system.dt = 5e-4;
  s.system.integrator = "semi-implicit-euler";
  s.generators.push_back(
      FluidBlockDesc{.min = {0, 0, 0}, .max = {0.04, 0.04, 0.1}, .spacing = 0.004, .density = 1000.0});
  s.forces.push_back(UniformFieldDesc{.g = {0, 0, -kG}});
  s.forces.push_back(PbfDesc{.smoothing_length = 0.008, .rest_density = 1000.0, .iterations = iterations});
  s.colliders.push_back(BoxDesc{.min = {0, 0, 0}, .max = {0.04, 0.04, 0.3}, .restitution = 0.0});
  return s;
}

double extra(const Diagnostics& d, const std::string& name) {
  for (const auto& [k, v] : d.extra)
    if (k == name) return v;
  ADD_FAILURE() << "no diagnostic " << name;
  return NAN;
}

// Every particle finite and inside [lo, hi] (the tank), or the first that is not.
std::string outside(const System& sys, Vec3 lo, Vec3 hi) {
  const ParticleStore& st = sys.store();
  for (std::size_t i = 0; i < st.size(); ++i) {
    const Vec3 x = test::position(sys, i), v = test::velocity(sys, i);
    for (int c = 0; c < 3; ++c)
      if (!(x[c] >= lo[c] && x[c] <= hi[c]) || !std::isfinite(v[c]))
        return "particle " + std::to_string(st.ids()[i]) + " at " + format_vec3(x) + ", velocity " + format_vec3(v);
  }
  return "";
}

TEST(Fluids, KernelsAreNormalisedAndTheGradientIsTheDerivative) {
  const double h = 0.3;
  // Integral of W over the ball of radius h, by the midpoint rule in r.
  const int n = 20000;
  double poly6 = 0.0, spiky = 0.0;
  for (int k = 0; k < n; ++k) {
    const double r = h * (k + 0.5) / n, dr = h / n;
    const double shell = 4.0 * std::numbers::pi * r * r * dr;
    poly6 += shell * Pbf::poly6(r * r, h);
    spiky += shell * 15.0 / (std::numbers::pi * std::pow(h, 6)) * std::pow(h - r, 3);
  }
  EXPECT_NEAR(poly6, 1.0, 1e-6);
  EXPECT_NEAR(spiky, 1.0, 1e-6);
  // grad W = g d, so dW/dr = g r: against a central difference of W_spiky.
  auto w = [&](double r) { return 15.0 / (std::numbers::pi * std::pow(h, 6)) * std::pow(h - r, 3); };
  for (double r : {0.01, 0.1, 0.2, 0.29}) {
    const double e = 1e-6;
    EXPECT_NEAR(Pbf::spiky_gradient_factor(r, h) * r, (w(r + e) - w(r - e)) / (2 * e),
                1e-6 * std::abs(w(r)) / r + 1e-9);
  }
  EXPECT_EQ(Pbf::spiky_gradient_factor(h, h), 0.0);
  EXPECT_EQ(Pbf::poly6(h * h, h), 0.0);
  // The lattice sum at h = 2 spacings is 1.0098, the figure the kernel's
  // calibration documents; at h = 4 spacings the SPH sum is rho_0.
  EXPECT_NEAR(Pbf::lattice_factor(1.0, 2.0), 1.0098, 1e-4);
  EXPECT_NEAR(Pbf::lattice_factor(1.0, 4.0), 1.0, 1e-4);
}

TEST(Fluids, HydrostaticColumnStaysIncompressibleAndSettles) {
  auto sys = build_system(column_scene(4));
  const std::size_t n0 = sys->store().size();
  ASSERT_EQ(n0, 2500u);
  // The column starts at the target density and first falls into the
  // compression that carries its weight: the bounds apply once that has
  // settled (0.25 s in; sanitizer builds stop at 0.4 s).
  const int steps = kReduced ? 800 : 2000, settled = 500;
  double peak = 0.0, last = 0.0, worst_max = 0.0, worst_mean = 0.0;
  for (int k = 1; k <= steps; ++k) {
    sys->step();
    if (k % 50 != 0) continue;
    const Diagnostics d = sys->diagnostics();
    peak = std::max(peak, d.kinetic);
    last = d.kinetic;
    if (k >= settled) {
      worst_max = std::max(worst_max, extra(d, "density_error_max"));
      worst_mean = std::max(worst_mean, extra(d, "density_error_mean"));
    }
    ASSERT_EQ(outside(*sys, {0, 0, 0}, {0.04, 0.04, 0.3}), "") << "step " << k;
  }
  std::printf("hydrostatic column: density error max %.4f mean %.5f, kinetic energy %.3g J of a peak %.3g J\n",
              worst_max, worst_mean, last, peak);
  EXPECT_EQ(sys->store().size(), n0);
  EXPECT_LT(worst_max, 0.02);
  EXPECT_LT(worst_mean, 0.005);
  EXPECT_LT(last, (kReduced ? 0.2 : 0.05) * peak);
}

TEST(Fluids, DensityErrorFallsAsIterationsRise) {
  const int steps = kReduced ? 120 : 300;
  double previous = INFINITY;
  for (int it : {1, 2, 4, 8}) {
    auto sys = build_system(column_scene(it));
    double sum = 0.0;
    int rows = 0;
    for (int k = 1; k <= steps; ++k) {
      sys->step();
      if (k > steps / 3 && k % 10 == 0) {
        sum += extra(sys->diagnostics(), "density_error_mean");
        ++rows;
      }
    }
    const double mean = sum / rows;
    std::printf("%d iterations: mean density error %.5f\n", it, mean);
    // Each doubling cuts the error by a quarter at least (measured: by 45%
    // to 55%).
    EXPECT_LT(mean, 0.75 * previous) << it << " iterations";
    previous = mean;
  }
}

// The surge front of Martin & Moyce's column (n^2 = 2: height 2a), Z = x / a
// at T = t sqrt(2 g / a), from their Figure 3 (a = 2.25 in) and from the
// same experiment as Koshizuka & Oka (1996) replot it, in T in [0.5, 2.5].
struct Surge {
  double T, Z;
};
constexpr Surge kMartinMoyce[] = {{0.769, 1.252}, {0.832, 1.217}, {1.153, 1.505}, {1.219, 1.474},
                                  {1.537, 1.892}, {1.935, 2.241}, {1.997, 2.292}, {2.323, 2.615}};

TEST(Fluids, DamBreakFollowsMartinAndMoyce) {
  SceneDesc s = load_scene(std::string(PARTIX_SCENES) + "/dam_break.toml");
  const auto* block = s.generators.at(0).get_if<FluidBlockDesc>();
  ASSERT_NE(block, nullptr);
  const double a = block->max.x - block->min.x;
  ASSERT_NEAR(block->max.z - block->min.z, 2.0 * a, 1e-12);
  const double t_scale = std::sqrt(2.0 * kG / a);
  // Sanitizer builds: the front's first half (T <= 1.3).
  const double t_last = (kReduced ? 1.3 : 2.4) / t_scale;
  auto sys = build_system(s);
  std::vector<Surge> sim{{0.0, 1.0}};
  while (sys->time() < t_last) {
    sys->step();
    // The front: the third farthest particle, so that one droplet ahead
    // does not count as the surge.
    const ParticleStore& st = sys->store();
    std::vector<double> x(st.component(Attr::Position, 0), st.component(Attr::Position, 0) + st.size());
    std::nth_element(x.begin(), x.end() - 3, x.end());
    sim.push_back({sys->time() * t_scale, (*(x.end() - 3) - block->min.x) / a});
  }
  EXPECT_EQ(outside(*sys, {0, 0, 0}, {0.5, 0.04, 0.4}), "");
  double worst = 0.0;
  for (const Surge& e : kMartinMoyce) {
    if (e.T > sim.back().T) continue;
    auto hi = std::lower_bound(sim.begin(), sim.end(), e.T, [](const Surge& p, double t) { return p.T < t; });
    auto lo = hi - 1;
    const double z = lo->Z + (hi->Z - lo->Z) * (e.T - lo->T) / (hi->T - lo->T);
    std::printf("T %.3f: Z %.3f, Martin & Moyce %.3f (ratio %.3f)\n", e.T, z, e.Z, z / e.Z);
    worst = std::max(worst, std::abs(z / e.Z - 1.0));
    EXPECT_NEAR(z / e.Z, 1.0, 0.15) << "T = " << e.T;
  }
  std::printf("largest deviation from the experiment: %.1f%%\n", 100.0 * worst);
}

TEST(Fluids, DoubleDamBreakStaysFiniteAndInsideFor10000Steps) {
  // Two columns at the ends of a closed tank meet in the middle, splash
  // and slosh: 2 x 10 x 4 x 20 particles at 1 cm.
  SceneDesc s;
  s.system.dt = 5e-4;
  s.system.integrator = "semi-implicit-euler";
  for (double x0 : {0.0, 0.4})
    s.generators.push_back(
        FluidBlockDesc{.min = {x0, 0, 0}, .max = {x0 + 0.1, 0.04, 0.2}, .spacing = 0.01, .density = 1000.0});
  s.forces.push_back(UniformFieldDesc{.g = {0, 0, -kG}});
  s.forces.push_back(PbfDesc{.smoothing_length = 0.02, .rest_density = 1000.0, .iterations = 4, .vorticity = 0.01});
  const Vec3 lo{0, 0, 0}, hi{0.5, 0.04, 0.4};
  s.colliders.push_back(BoxDesc{.min = lo, .max = hi, .restitution = 0.0});
  auto sys = build_system(s);
  const std::size_t n0 = sys->store().size();
  ASSERT_EQ(n0, 1600u);
  const int steps = kReduced ? 1000 : 10000;
  double worst = 0.0;
  for (int k = 1; k <= steps; ++k) {
    sys->step();
    if (k % 100 != 0) continue;
    ASSERT_EQ(outside(*sys, lo, hi), "") << "step " << k;
    worst = std::max(worst, extra(sys->diagnostics(), "density_error_max"));
  }
  EXPECT_EQ(sys->store().size(), n0);
  std::printf("double dam break: %d steps, largest compression %.3f\n", steps, worst);
  // A splash compresses the liquid where the columns meet, never by much
  // (measured: 0.4%).
  EXPECT_LT(worst, 0.02);
}

TEST(Fluids, PourFillsTheTankAtTheEmittersRateWithoutLoss) {
  SceneDesc s = load_scene(std::string(PARTIX_SCENES) + "/pour.toml");
  const double rate = s.emitters.at(0).rate;
  auto sys = build_system(s);
  const int steps = kReduced ? 200 : 1200;
  double worst = 0.0;
  for (int k = 1; k <= steps; ++k) {
    sys->step();
    if (k % 100 != 0) continue;
    ASSERT_EQ(outside(*sys, {0, 0, 0}, {0.1, 0.1, 0.3}), "") << "step " << k;
    worst = std::max(worst, extra(sys->diagnostics(), "density_error_max"));
  }
  // Every particle emitted is still there, at the emitter's rate.
  EXPECT_EQ(sys->store().size(), sys->emitted());
  EXPECT_EQ(sys->culled(), 0u);
  // (within the fraction each emitter carries between steps, and one step)
  EXPECT_NEAR(static_cast<double>(sys->emitted()), rate * sys->time(), 2.0);
  std::printf("pour: %zu particles at t = %.2f s, largest compression %.3f\n", sys->store().size(), sys->time(), worst);
  // The jet's impact compresses the pool a little, never by much.
  EXPECT_LT(worst, 0.05);
}

TEST(Fluids, SameBitsWithOneTwoAndThreeThreads) {
  SceneDesc s = load_scene(std::string(PARTIX_SCENES) + "/dam_break.toml");
  s.forces.at(1).get_if<PbfDesc>()->vorticity = 0.05;  // the vorticity passes too
  std::uint64_t first = 0;
  for (int threads : {1, 2, 3}) {
    s.system.threads = threads;
    auto sys = build_system(s);
    for (int k = 0; k < (kReduced ? 5 : 40); ++k) sys->step();
    const std::uint64_t h = test::state_hash(sys->store());
    if (threads == 1) first = h;
    EXPECT_EQ(h, first) << threads << " threads";
  }
}

TEST(Fluids, VorticityConfinementKeepsAVortexSpinning) {
  // A slab of liquid spinning about z in a closed box, no gravity:
  // XSPH viscosity and the solver's noise drain its rotation, which
  // confinement puts back where the vorticity is.
  auto spin_left = [](double epsilon) {
    SceneDesc s;
    s.system.dt = 1e-3;
    s.system.integrator = "semi-implicit-euler";
    s.generators.push_back(
        FluidBlockDesc{.min = {0, 0, 0}, .max = {0.1, 0.1, 0.02}, .spacing = 0.005, .density = 1000.0});
    s.forces.push_back(
        PbfDesc{.smoothing_length = 0.01, .iterations = 2, .xsph_viscosity = 0.05, .vorticity = epsilon});
    s.colliders.push_back(BoxDesc{.min = {0, 0, 0}, .max = {0.1, 0.1, 0.02}, .restitution = 0.0});
    auto sys = build_system(s);
    ParticleStore& st = sys->store();
    for (std::size_t i = 0; i < st.size(); ++i) {
      const double x = st.component(Attr::Position, 0)[i] - 0.05, y = st.component(Attr::Position, 1)[i] - 0.05;
      st.component(Attr::Velocity, 0)[i] = -2.0 * y;  // solid rotation, 2 rad/s
      st.component(Attr::Velocity, 1)[i] = 2.0 * x;
    }
    const double e0 = sys->diagnostics().kinetic;
    for (int k = 0; k < (kReduced ? 60 : 200); ++k) sys->step();
    return sys->diagnostics().kinetic / e0;
  };
  const double plain = spin_left(0.0), confined = spin_left(0.02);
  std::printf("kinetic energy left: %.3f without confinement, %.3f with\n", plain, confined);
  EXPECT_LT(plain, 0.95);
  EXPECT_GT(confined, plain + 0.02);
}

}  // namespace
}  // namespace partix
