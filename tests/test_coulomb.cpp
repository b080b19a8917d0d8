// Coulomb forces against known answers: Coulomb's law, the tree against
// direct summation for signed charges, Rutherford scattering, Coulomb
// crystals in a harmonic trap, and the same bits on any thread count.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "partix/forces/coulomb.hpp"
#include "partix/forces/drag.hpp"
#include "partix/forces/em_field.hpp"
#include "test_util.hpp"

namespace partix {
namespace {

BodyDesc ion(Vec3 x, Vec3 v, double q, double m = 1.0) {
  return {.position = x, .velocity = v, .mass = m, .set = {AttributeFill::constant(Attr::Charge, q)}};
}

using test::position;
using test::velocity;

// Accelerations of one kernel at the store's state (3 x n).
std::vector<Vec3> field(const ParticleStore& s, const ForceKernel& k) {
  test::KernelState ks(s, k);
  std::vector<double> a(s.vec_len(), 0.0);
  k.accumulate(ks.state, a.data());
  std::vector<Vec3> out(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) out[i] = {a[i], a[s.stride() + i], a[2 * s.stride() + i]};
  return out;
}

TEST(Coulomb, TwoChargesObeyCoulombsLaw) {
  for (CoulombSolver solver : {CoulombSolver::Direct, CoulombSolver::Tree}) {
    SceneDesc s;
    s.forces.push_back(CoulombDesc{.solver = solver, .k = 2.0});
    s.bodies = {ion({0.0, 0.0, 0.0}, {}, 3.0, 2.0), ion({0.0, 1.5, 0.0}, {}, -0.5, 4.0)};
    auto sys = build_system(s);
    const auto a = field(sys->store(), *sys->kernels()[0]);
    // |F| = k |q1 q2| / r^2 = 2 * 1.5 / 2.25, attractive: 1 pulled to +y.
    const double f = 2.0 * 1.5 / 2.25;
    EXPECT_NEAR(a[0].y, f / 2.0, 1e-14);
    EXPECT_NEAR(a[1].y, -f / 4.0, 1e-14);
    EXPECT_EQ(a[0].x, 0.0);
    // Potential energy k q1 q2 / r.
    EXPECT_NEAR(sys->diagnostics().potential, 2.0 * 3.0 * -0.5 / 1.5, 1e-14);
  }
}

struct TreeError {
  double median, p99;
};

// Relative force error of the tree against direct summation at N.
TreeError tree_error(std::size_t n, bool neutral, double theta, int order) {
  SceneDesc s;
  UniformBoxDesc box{.count = static_cast<std::int64_t>(n), .min = {-1, -1, -1}, .max = {1, 1, 1}, .speed = 0.0};
  GeneratorDesc g(box);
  g.set = {neutral ? AttributeFill::cycle(Attr::Charge, {1.0, -1.0}) : AttributeFill::constant(Attr::Charge, 1.0)};
  s.generators.push_back(g);
  s.forces.push_back(CoulombDesc{.solver = CoulombSolver::Direct});
  auto sys = build_system(s);
  const TreeCoulomb tree({.theta = theta, .order = order});
  const auto ref = field(sys->store(), *sys->kernels()[0]);
  const auto got = field(sys->store(), tree);
  std::vector<double> err(n);
  for (std::size_t i = 0; i < n; ++i) err[i] = norm(got[i] - ref[i]) / norm(ref[i]);
  std::sort(err.begin(), err.end());
  return {err[n / 2], err[n * 99 / 100]};
}

TEST(Coulomb, TreeAgainstDirectForNeutralAndOneSignedCharges) {
#ifdef PARTIX_SANITIZED
  const std::size_t n = 2000;
#else
  const std::size_t n = 10000;
#endif
  for (bool neutral : {true, false}) {
    const char* what = neutral ? "neutral plasma" : "one-signed cloud";
    TreeError by_order[4];
    for (int order = 1; order <= 3; ++order) {
      by_order[order] = tree_error(n, neutral, 0.5, order);
      std::printf("%s, N = %zu, theta 0.5, order %d: median %.2e, 99th percentile %.2e\n", what, n, order,
                  by_order[order].median, by_order[order].p99);
    }
    EXPECT_LE(by_order[3].median, 1e-3) << what;
    // Each order's terms are right only if they improve the forces.
    EXPECT_LT(by_order[2].median, by_order[1].median) << what;
    EXPECT_LT(by_order[3].median, by_order[2].median) << what;
    // The error falls with theta.
    double last = 0.0;
    for (double th : {0.2, 0.35, 0.5, 0.7}) {
      const TreeError e = tree_error(n, neutral, th, 3);
      std::printf("%s, theta %.2f: median %.2e, 99th percentile %.2e\n", what, th, e.median, e.p99);
      EXPECT_GT(e.median, last) << what << " theta " << th;
      last = e.median;
    }
  }
}

TEST(Coulomb, TreePotentialMatchesDirect) {
  SceneDesc s;
  GeneratorDesc g(UniformBoxDesc{.count = 3000, .min = {-1, -1, -1}, .max = {1, 1, 1}, .speed = 0.0});
  g.set = {AttributeFill::uniform(Attr::Charge, -1.0, 2.0)};
  s.generators.push_back(g);
  s.forces.push_back(CoulombDesc{.solver = CoulombSolver::Direct, .softening = 0.01});
  auto sys = build_system(s);
  const auto& direct = dynamic_cast<const DirectCoulomb&>(*sys->kernels()[0]);
  const TreeCoulomb tree({.softening = 0.01, .theta = 0.4});
  const test::KernelState a(sys->store(), direct), b(sys->store(), tree);
  const double ud = direct.potential(a.state), ut = tree.potential(b.state);
  EXPECT_NEAR(ut / ud, 1.0, 1e-4);
}

// Rutherford: tan(theta/2) = k q1 q2 / (mu v^2 b) with v and b at infinity.
// The simulation starts at a finite distance, so the asymptotic directions
// are read from the conserved Laplace-Runge-Lenz vector A = v x h + kappa r^
// (kappa = k q1 q2 / mu) of the initial and the final relative state:
// A = v_inf u x h + kappa u outgoing, v_inf u x h - kappa u incoming. Any
// integration error in the encounter shows in the final A.
TEST(Coulomb, RutherfordDeflectionAgainstImpactParameter) {
  const double kq = 0.5, mu = 0.5, kappa = kq / mu, R = 200.0, u = 1.0;
  for (double b : {0.25, 1.0, 4.0}) {
    SceneDesc s;
    s.system.integrator = "dopri5";
    s.system.dt = 0.01;
    s.system.integrator_options.adaptive.rtol = 1e-12;
    s.system.integrator_options.adaptive.atol = 1e-12;
    s.forces.push_back(CoulombDesc{.solver = CoulombSolver::Direct, .k = kq});
    const Vec3 r0{-R, b, 0.0}, v0{u, 0.0, 0.0};
    s.bodies = {ion(r0 * -0.5, v0 * -0.5, 1.0), ion(r0 * 0.5, v0 * 0.5, 1.0)};
    auto sys = build_system(s);
    auto relative = [&](Vec3& r, Vec3& v) {
      r = position(*sys, 1) - position(*sys, 0);
      v = velocity(*sys, 1) - velocity(*sys, 0);
    };
    const double energy = 0.5 * mu * u * u + kq / norm(r0);
    const double vinf = std::sqrt(2.0 * energy / mu);
    const double hz = r0.x * v0.y - r0.y * v0.x, binf = std::abs(hz) / vinf;
    const double predicted = 2.0 * std::atan(kappa / (vinf * vinf * binf));
    // Solves A = (sign kappa I + v_inf h_z J) u for the unit vector u,
    // J u = u x z = (u_y, -u_x).
    auto direction = [&](const Vec3& r, const Vec3& v, double sign) {
      const Vec3 A = cross(v, Vec3{0.0, 0.0, hz}) + r * (kappa / norm(r));
      const double a = sign * kappa, c = vinf * hz;
      // [[a, c], [-c, a]] u = A
      const double det = a * a + c * c;
      return Vec3{(a * A.x - c * A.y) / det, (c * A.x + a * A.y) / det, 0.0};
    };
    Vec3 r, v;
    relative(r, v);
    const Vec3 in = direction(r, v, -1.0);
    while (sys->time() < 2.0 * R / u) sys->step();
    relative(r, v);
    const Vec3 out = direction(r, v, 1.0);
    const double deflection = std::atan2(norm(cross(in, out)), dot(in, out));
    std::printf("b = %.2f: deflection %.12f rad, Rutherford %.12f rad, difference %.1e\n", b, deflection, predicted,
                deflection - predicted);
    EXPECT_NEAR(deflection, predicted, 1e-8 * predicted) << "b " << b;
    // The far-field velocity has nearly turned by it as well (finite R).
    const double turned = std::acos(dot(v, v0) / (norm(v) * norm(v0)));
    EXPECT_NEAR(turned, predicted, 4.0 * b / R);
  }
}

// A linear Paul trap (strong radial, weak axial confinement, omega_z = 1)
// with drag: ions settle where the trap and their repulsion balance.
// l = (k q^2 / (m omega_z^2))^(1/3): 2 ions at +-(1/4)^(1/3) l, 3 at 0 and
// +-(5/4)^(1/3) l.
std::vector<double> chain(const std::vector<double>& z0, const std::string& integrator) {
  SceneDesc s;
  s.system.dt = 0.01;
  s.system.integrator = integrator;
  s.forces.push_back(EmFieldDesc{.electric = ElectricShape::Harmonic, .stiffness = {100.0, 100.0, 1.0}});
  s.forces.push_back(CoulombDesc{.solver = CoulombSolver::Direct});
  s.forces.push_back(DragDesc{.linear = 1.0});
  for (std::size_t i = 0; i < z0.size(); ++i) s.bodies.push_back(ion({0.01 * (i + 1.0), -0.02, z0[i]}, {}, 1.0));
  auto sys = build_system(s);
  for (int k = 0; k < 8000; ++k) sys->step();
  std::vector<double> z;
  for (std::size_t i = 0; i < z0.size(); ++i) {
    EXPECT_LT(std::hypot(position(*sys, i).x, position(*sys, i).y), 1e-9);
    z.push_back(position(*sys, i).z);
  }
  std::sort(z.begin(), z.end());
  return z;
}

TEST(Coulomb, TwoAndThreeIonCrystalSpacing) {
  for (const char* integrator : {"boris", "rk4"}) {
    const std::vector<double> two = chain({-1.0, 0.3}, integrator);
    const double a2 = std::cbrt(0.25), a3 = std::cbrt(1.25);
    EXPECT_NEAR(two[0], -a2, 1e-6) << integrator;
    EXPECT_NEAR(two[1], a2, 1e-6) << integrator;
    const std::vector<double> three = chain({-1.5, 0.2, 0.9}, integrator);
    EXPECT_NEAR(three[0], -a3, 1e-6) << integrator;
    EXPECT_NEAR(three[1], 0.0, 1e-6) << integrator;
    EXPECT_NEAR(three[2], a3, 1e-6) << integrator;
  }
  // Five ions against the equilibrium positions James (1998) tabulates to
  // four decimals: 0, +-0.8221, +-1.7429 l.
  const std::vector<double> five = chain({-2.0, -0.7, 0.1, 0.9, 2.2}, "boris");
  const double james[5] = {-1.7429, -0.8221, 0.0, 0.8221, 1.7429};
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(five[i], james[i], 5e-5) << "ion " << i;
}

// An isotropic trap (omega = 1, l = 1) with many ions: a Coulomb ball of
// concentric shells. The cold-fluid limit is a uniform sphere of density
// 3 / (4 pi l^3), radius N^(1/3) l; the shells are the gaps in the sorted
// radii.
TEST(Coulomb, IonsInAnIsotropicTrapFormConcentricShells) {
#ifdef PARTIX_SANITIZED
  const int n = 150, steps = 2500;
#else
  const int n = 1000, steps = 6000;
#endif
  SceneDesc s;
  s.system.dt = 0.02;
  s.system.integrator = "boris";
  s.forces.push_back(EmFieldDesc{.electric = ElectricShape::Harmonic, .stiffness = {1.0, 1.0, 1.0}});
  s.forces.push_back(CoulombDesc{.solver = CoulombSolver::Direct});
  s.forces.push_back(DragDesc{.linear = 0.5});
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double r0 = std::cbrt(static_cast<double>(n));
  while (s.bodies.size() < static_cast<std::size_t>(n)) {
    const Vec3 p{u(rng), u(rng), u(rng)};
    if (dot(p, p) <= 1.0) s.bodies.push_back(ion(p * r0, {}, 1.0));
  }
  auto sys = build_system(s);
  for (int k = 0; k < steps; ++k) sys->step();
  std::vector<double> r(n);
  for (int i = 0; i < n; ++i) r[i] = norm(position(*sys, i));
  std::sort(r.begin(), r.end());
  // Shells: peaks of the histogram of radii (bins of l/4), a bin fuller
  // than the two on either side; the shell's radius is the mean of the
  // ions within l/2 of the peak. Ions between shells (defects of the quench)
  // do not split or join shells as a gap rule would.
  const double w = 0.25;
  const int bins = static_cast<int>(r.back() / w) + 3;
  std::vector<int> hist(bins, 0);
  for (double x : r) ++hist[static_cast<int>(x / w)];
  std::vector<std::pair<double, int>> shells;  // mean radius, ions
  for (int b = 0; b < bins; ++b) {
    bool peak = hist[b] >= 3;
    for (int o = 1; o <= 2 && peak; ++o)
      peak = (b - o < 0 || hist[b] > hist[b - o]) && (b + o >= bins || hist[b] >= hist[b + o]);
    if (!peak) continue;
    const double centre = (b + 0.5) * w;
    double sum = 0.0;
    int count = 0;
    for (double x : r)
      if (std::abs(x - centre) <= 0.5) sum += x, ++count;
    shells.push_back({sum / count, count});
  }
  std::printf("%d ions, shells (radius / l: ions within l/2):", n);
  for (const auto& [radius, c] : shells) std::printf(" %.3f: %d", radius, c);
  std::printf("; outermost ion %.3f, cold-fluid radius %.3f\n", r.back(), r0);
  ASSERT_GE(shells.size(), n >= 1000 ? 5u : 2u);
  // Evenly spaced: the outer spacings agree within 20 %.
  if (shells.size() >= 4) {
    const std::size_t m = shells.size();
    double lo = 1e300, hi = 0.0;
    for (std::size_t i = m - 3; i < m; ++i) {
      const double sp = shells[i].first - shells[i - 1].first;
      lo = std::min(lo, sp), hi = std::max(hi, sp);
    }
    EXPECT_LT(hi / lo, 1.2);
  }
  // The cold fluid would fill a sphere of radius N^(1/3) l; the shells
  // split it into layers about one spacing thick, each ion layer at the
  // middle of its layer: the outer shell lies half a spacing inside.
  EXPECT_LT(r.back(), r0);
  const double spacing = (shells.back().first - shells.front().first) / static_cast<double>(shells.size() - 1);
  std::printf("mean spacing %.3f l; outer shell %.3f l, cold-fluid edge minus half a spacing %.3f l\n", spacing,
              shells.back().first, r0 - 0.5 * spacing);
  EXPECT_NEAR(shells.back().first, r0 - 0.5 * spacing, 0.03 * r0);
  // Shells hold ions like spheres' areas: the outer one the most.
  EXPECT_EQ(std::max_element(shells.begin(), shells.end(), [](auto& a, auto& b) { return a.second < b.second; })->first,
            shells.back().first);
}

// The tree Coulomb kernel, an external field and the Boris pusher give the
// same bits on 1, 2 and 3 threads.
TEST(Coulomb, SameBitsOnOneTwoAndThreeThreads) {
  auto run = [](int threads) {
    SceneDesc s;
    s.system.threads = threads;
    s.system.dt = 1e-3;
    s.system.integrator = "boris";
    GeneratorDesc g(UniformBoxDesc{.count = 5000, .min = {-1, -1, -1}, .max = {1, 1, 1}, .speed = 0.5});
    g.set = {AttributeFill::cycle(Attr::Charge, {1.0, -1.0})};
    s.generators.push_back(g);
    s.forces.push_back(CoulombDesc{.softening = 0.01});
    s.forces.push_back(EmFieldDesc{.magnetic = MagneticShape::Uniform, .B = {0.0, 0.0, 5.0}});
    auto sys = build_system(s);
    for (int k = 0; k < 10; ++k) sys->step();
    return test::state_hash(sys->store());
  };
  const std::uint64_t h1 = run(1);
  EXPECT_EQ(run(2), h1);
  EXPECT_EQ(run(3), h1);
}

// A Coulomb N-body system conserves energy and momentum under leapfrog.
TEST(Coulomb, PlasmaConservesEnergyAndMomentum) {
  SceneDesc s;
  s.system.dt = 1e-3;
  s.system.integrator = "leapfrog";
  GeneratorDesc g(UniformBoxDesc{.count = 400, .min = {-1, -1, -1}, .max = {1, 1, 1}, .speed = 0.2});
  g.set = {AttributeFill::cycle(Attr::Charge, {1.0, -1.0})};
  s.generators.push_back(g);
  s.forces.push_back(CoulombDesc{.solver = CoulombSolver::Direct, .k = 0.01, .softening = 0.05});
  auto sys = build_system(s);
  const Diagnostics d0 = sys->diagnostics();
  for (int k = 0; k < 2000; ++k) sys->step();
  const Diagnostics d1 = sys->diagnostics();
  EXPECT_NEAR(d1.energy(), d0.energy(), 1e-4 * std::abs(d0.kinetic));
  EXPECT_LT(norm(d1.momentum - d0.momentum), 1e-12);
}

}  // namespace
}  // namespace partix
