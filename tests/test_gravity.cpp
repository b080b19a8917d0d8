#include <gtest/gtest.h>

#include <oneapi/tbb/task_arena.h>

#include <algorithm>
#include <cmath>

#include "test_util.hpp"

namespace partix {
namespace {

using test::kReduced;

struct Field {
  std::vector<double> a;  // 3*stride
  std::vector<double> phi;
};

Field evaluate(const System& sys, const ForceKernel& k) {
  const ParticleStore& s = sys.store();
  Field f{std::vector<double>(s.vec_len(), 0.0), std::vector<double>(s.size(), 0.0)};
  const test::KernelState ks(s, k);
  const ForceState& fs = ks.state;
  k.accumulate(fs, f.a.data());
  if (auto* d = dynamic_cast<const DirectGravity*>(&k)) d->potentials(fs, f.phi.data());
  if (auto* b = dynamic_cast<const BarnesHutGravity*>(&k)) b->potentials(fs, f.phi.data());
  return f;
}

std::unique_ptr<System> plummer(std::int64_t n, GravityDesc g, std::uint64_t seed = 1) {
  SceneDesc s;
  s.system.seed = seed;
  s.forces.push_back(g);
  s.generators.push_back(PlummerDesc{.count = n});
  return build_system(s);
}

// Sorted relative force errors |a_tree - a_direct| / |a_direct|.
std::vector<double> relative_errors(const System& sys, const Field& tree, const Field& ref) {
  const std::size_t n = sys.store().size(), st = sys.store().stride();
  std::vector<double> e(n);
  for (std::size_t i = 0; i < n; ++i) {
    double d2 = 0, r2 = 0;
    for (int c = 0; c < 3; ++c) {
      const double d = tree.a[c * st + i] - ref.a[c * st + i];
      d2 += d * d, r2 += ref.a[c * st + i] * ref.a[c * st + i];
    }
    e[i] = std::sqrt(d2 / r2);
  }
  std::sort(e.begin(), e.end());
  return e;
}

double quantile(const std::vector<double>& sorted, double q) {
  return sorted[static_cast<std::size_t>(q * static_cast<double>(sorted.size() - 1))];
}

TEST(Gravity, BarnesHutMatchesDirectOnPlummerAndErrorsFallWithTheta) {
  const std::int64_t n = kReduced ? 2000 : 10000;
  auto sys = plummer(n, {.solver = GravitySolver::Direct});
  const Field ref = evaluate(*sys, *sys->kernels()[0]);
  double last_median = 0, last_p99 = 0;
  for (double theta : {1.0, 0.7, 0.5, 0.3}) {
    const BarnesHutGravity quad({.theta = theta}), mono({.theta = theta, .quadrupole = false});
    const auto eq = relative_errors(*sys, evaluate(*sys, quad), ref);
    const auto em = relative_errors(*sys, evaluate(*sys, mono), ref);
    const double median = quantile(eq, 0.5), p99 = quantile(eq, 0.99);
    RecordProperty("theta_" + std::to_string(static_cast<int>(theta * 100)),
                   std::to_string(median) + " / " + std::to_string(p99) + " (monopole " +
                       std::to_string(quantile(em, 0.5)) + " / " + std::to_string(quantile(em, 0.99)) + ")");
    std::printf("theta %.1f: quadrupole median %.3g p99 %.3g | monopole median %.3g p99 %.3g\n", theta, median, p99,
                quantile(em, 0.5), quantile(em, 0.99));
    if (theta == 0.5) {
      EXPECT_LE(median, 5e-4);
      EXPECT_LE(p99, 3e-3);
    }
    EXPECT_LT(median, quantile(em, 0.5)) << "quadrupoles must help at theta " << theta;
    if (last_median > 0) {
      EXPECT_LT(median, last_median) << theta;
      EXPECT_LT(p99, last_p99) << theta;
    }
    last_median = median, last_p99 = p99;
  }
}

// Mixed precision must meet the same bars as double.
TEST(Gravity, MixedPrecisionMeetsTheAccuracyBars) {
  auto sys = plummer(kReduced ? 2000 : 10000, {.solver = GravitySolver::Direct});
  const Field ref = evaluate(*sys, *sys->kernels()[0]);
  const BarnesHutGravity mixed({.theta = 0.5, .precision = GravityPrecision::Mixed});
  const auto e = relative_errors(*sys, evaluate(*sys, mixed), ref);
  std::printf("mixed theta 0.5: median %.3g p99 %.3g\n", quantile(e, 0.5), quantile(e, 0.99));
  EXPECT_LE(quantile(e, 0.5), 5e-4);
  EXPECT_LE(quantile(e, 0.99), 3e-3);
  // theta = 0 opens every cell: what is left is the single-precision
  // round-off of the pair sums, ~1e-6.
  const auto exact = relative_errors(
      *sys, evaluate(*sys, BarnesHutGravity({.theta = 0.0, .precision = GravityPrecision::Mixed})), ref);
  EXPECT_LT(quantile(exact, 0.99), 1e-5);
  const auto exact_d = relative_errors(*sys, evaluate(*sys, BarnesHutGravity({.theta = 0.0})), ref);
  EXPECT_LT(quantile(exact_d, 0.99), 1e-13);
}

// (m x) / m is not always x in floating point: a one-particle leaf's centre
// of mass could land an ulp outside its own box, the walk then took the
// particle's own leaf for a distant cell and the particle attracted itself
// across 1e-16 (|a| ~ 1e29 at zero softening, issue 12). Every node's
// centre of mass lies in its box, and such a particle's force is right.
TEST(Gravity, CentreOfMassStaysInItsBoxAndNoParticleAttractsItself) {
  const double m = 1e-3;
  std::vector<double> xs;
  for (double x = 0.1; xs.size() < 20; x = std::nextafter(x * 1.0137, 2.0))
    if ((m * x) / m != x) xs.push_back(x);
  ASSERT_EQ(xs.size(), 20u);
  SceneDesc s;
  s.system.uniform_mass = m;
  s.forces.push_back(GravityDesc{.solver = GravitySolver::Direct, .softening = 0.0});
  // Twenty such particles spread out (one leaf each at leaf size 1) and a
  // cluster far away.
  for (std::size_t k = 0; k < xs.size(); ++k)
    s.bodies.push_back({.position = {xs[k] + static_cast<double>(k), xs[k], -xs[k]}});
  for (int k = 0; k < 200; ++k) s.bodies.push_back({.position = {40.0 + 0.01 * k, 0.5 * std::sin(k), 0.3 * k * 1e-2}});
  auto sys = build_system(s);
  for (int leaf : {1, 2, 16}) {
    const BarnesHutGravity tree({.softening = 0.0, .theta = 0.5, .leaf_size = leaf, .group_size = 1});
    const test::KernelState ks(sys->store(), tree);
    for (std::size_t k = 0; k < ks.tree.nodes().size(); ++k)
      for (int d = 0; d < 3; ++d) {
        ASSERT_GE(ks.tree.cells()[k].com[d], ks.tree.nodes()[k].lo[d]);
        ASSERT_LE(ks.tree.cells()[k].com[d], ks.tree.nodes()[k].hi[d]);
      }
    const Field t = evaluate(*sys, tree), ref = evaluate(*sys, *sys->kernels()[0]);
    const std::vector<double> e = relative_errors(*sys, t, ref);
    EXPECT_LT(e.back(), 0.1) << "leaf " << leaf;
  }
}

// The case that found it: a Plummer sphere of 1000 at zero softening under
// leapfrog for 10,000 steps of 1e-3. At every 10th step the tree's
// accelerations against direct summation on the same state: no particle
// off by more than 5% of the largest acceleration, the median within the
// theta = 0.5 bar; the energy stays bounded.
TEST(Gravity, ZeroSofteningTreeMatchesDirectOverAnEvolvingSystem) {
  const int steps = kReduced ? 1000 : 10000;
  SceneDesc s;
  s.system.dt = 1e-3;
  s.forces.push_back(GravityDesc{.softening = 0.0, .theta = 0.5});
  s.generators.push_back(PlummerDesc{.count = 1000});
  auto sys = build_system(s);
  const DirectGravity direct({.solver = GravitySolver::Direct, .softening = 0.0});
  const double e0 = sys->diagnostics().energy();
  double worst = 0.0, worst_median = 0.0;
  for (int k = 1; k <= steps; ++k) {
    sys->step();
    if (k % 10 != 0) continue;
    const Field t = evaluate(*sys, *sys->kernels()[0]), ref = evaluate(*sys, direct);
    const std::size_t n = sys->store().size(), st = sys->store().stride();
    double amax = 0.0, dmax = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      double a2 = 0.0, d2 = 0.0;
      for (int c = 0; c < 3; ++c) {
        a2 += ref.a[c * st + i] * ref.a[c * st + i];
        d2 += (t.a[c * st + i] - ref.a[c * st + i]) * (t.a[c * st + i] - ref.a[c * st + i]);
      }
      amax = std::max(amax, std::sqrt(a2)), dmax = std::max(dmax, std::sqrt(d2));
    }
    worst = std::max(worst, dmax / amax);
    worst_median = std::max(worst_median, quantile(relative_errors(*sys, t, ref), 0.5));
    ASSERT_LT(dmax / amax, 0.05) << "step " << k;
  }
  std::printf("%d steps: largest tree-direct difference %.2e of the largest acceleration, worst median %.2e\n", steps,
              worst, worst_median);
  EXPECT_LT(worst_median, 1e-3);
  // Close encounters at zero softening and a fixed step cost leapfrog
  // accuracy (a 25% energy change here, the integrator's, not the tree's);
  // the self-attraction made it 1e50.
  const double e1 = sys->diagnostics().energy();
  EXPECT_TRUE(std::isfinite(e1) && std::abs(e1) < 10.0 * std::abs(e0)) << e1;
}

TEST(Gravity, TreePotentialMatchesDirect) {
  auto sys = plummer(kReduced ? 1000 : 5000, {.solver = GravitySolver::Direct});
  const ForceState fs{sys->store(), sys->store().vec(Attr::Position), sys->store().vec(Attr::Velocity), 0.0};
  const double w_direct = sys->kernels()[0]->potential(fs);
  const BarnesHutGravity tree({.theta = 0.5});
  const double w_tree = tree.potential(test::KernelState(sys->store(), tree).state);
  EXPECT_NEAR(w_tree / w_direct, 1.0, 1e-4);
  EXPECT_NEAR(w_direct, -0.5, 0.03);  // a Plummer sphere in N-body units has W = -1/2
}

TEST(Gravity, DirectTwoBodiesIsNewtonExactly) {
  SceneDesc s;
  s.bodies.push_back({.position = {0, 0, 0}, .mass = 3.0});
  s.bodies.push_back({.position = {2, 0, 0}, .mass = 5.0});
  s.forces.push_back(GravityDesc{.solver = GravitySolver::Direct, .G = 2.0, .softening = 0.0});
  auto sys = build_system(s);
  const Field f = evaluate(*sys, *sys->kernels()[0]);
  EXPECT_DOUBLE_EQ(f.a[0], 2.0 * 5.0 / 4.0);  // toward +x
  EXPECT_DOUBLE_EQ(f.a[1], -2.0 * 3.0 / 4.0);
  const ForceState fs{sys->store(), sys->store().vec(Attr::Position), sys->store().vec(Attr::Velocity), 0.0};
  EXPECT_DOUBLE_EQ(sys->kernels()[0]->potential(fs), -2.0 * 3.0 * 5.0 / 2.0);
}

TEST(Gravity, DirectConservesMomentumAndPotentialIsThePairSum) {
  SceneDesc s;
  s.forces.push_back(GravityDesc{.solver = GravitySolver::Direct, .softening = 0.05});
  for (int i = 0; i < 200; ++i)
    s.bodies.push_back(
        {.position = {std::sin(1.3 * i), std::cos(0.7 * i), std::sin(0.3 * i * i)}, .mass = 1.0 + (i % 7)});
  auto sys = build_system(s);
  const ParticleStore& st = sys->store();
  const Field f = evaluate(*sys, *sys->kernels()[0]);
  double p[3] = {0, 0, 0}, scale = 0;
  for (std::size_t i = 0; i < st.size(); ++i)
    for (int c = 0; c < 3; ++c)
      p[c] += st.mass(i) * f.a[c * st.stride() + i], scale += std::abs(st.mass(i) * f.a[c * st.stride() + i]);
  for (double v : p) EXPECT_LT(std::abs(v), 1e-14 * scale);
  double brute = 0;
  const double* x = st.vec(Attr::Position);
  for (std::size_t i = 0; i < st.size(); ++i)
    for (std::size_t j = i + 1; j < st.size(); ++j) {
      double r2 = 0.05 * 0.05;
      for (int c = 0; c < 3; ++c) r2 += std::pow(x[c * st.stride() + i] - x[c * st.stride() + j], 2);
      brute -= st.mass(i) * st.mass(j) / std::sqrt(r2);
    }
  const ForceState fs{st, x, st.vec(Attr::Velocity), 0.0};
  EXPECT_NEAR(sys->kernels()[0]->potential(fs), brute, 1e-12 * std::abs(brute));
}

// Degenerate inputs: no crash, no NaN, and the tree still matches direct
// summation where forces are defined. Errors are measured against the
// force scale sum_j m_j / (r_ij^2 + eps^2): on a line the net force is a
// near-cancellation, and a relative error of the net would measure the
// cancellation, not the tree.
void expect_tree_matches_direct(SceneDesc s, double tol, const char* what) {
  const double eps = 0.01;
  s.forces = {GravityDesc{.solver = GravitySolver::Direct, .softening = eps}};
  auto sys = build_system(s);
  const Field ref = evaluate(*sys, *sys->kernels()[0]);
  const Field tree = evaluate(*sys, BarnesHutGravity({.softening = eps, .theta = 0.5, .leaf_size = 4}));
  const ParticleStore& st = sys->store();
  const std::size_t n = st.size(), sd = st.stride();
  const double* x = st.vec(Attr::Position);
  for (std::size_t i = 0; i < n; ++i) {
    double scale = 0.0, err2 = 0.0;
    for (std::size_t j = 0; j < n; ++j) {
      double r2 = eps * eps;
      for (int c = 0; c < 3; ++c) r2 += std::pow(x[c * sd + i] - x[c * sd + j], 2);
      if (j != i) scale += st.mass(j) / r2;
    }
    for (int c = 0; c < 3; ++c) {
      ASSERT_TRUE(std::isfinite(tree.a[c * sd + i])) << what;
      err2 += std::pow(tree.a[c * sd + i] - ref.a[c * sd + i], 2);
    }
    EXPECT_LE(std::sqrt(err2), tol * scale + 1e-300) << what << " particle " << i;
  }
}

TEST(Gravity, DegenerateInputs) {
  SceneDesc coincident, line, far, zero, two, one, none;
  for (int i = 0; i < 100; ++i) coincident.bodies.push_back({.position = {1, 2, 3}});
  for (int i = 0; i < 300; ++i) line.bodies.push_back({.position = {0.01 * i, 0, 0}});
  far.generators.push_back(PlummerDesc{.count = 2000});
  far.bodies.push_back({.position = {1e8, 0, 0}});
  for (int i = 0; i < 200; ++i)
    zero.bodies.push_back({.position = {std::sin(i * 1.0), std::cos(i * 2.0), 0.1 * i}, .mass = i % 3 ? 1.0 : 0.0});
  two.bodies = {BodyDesc{.position = {0, 0, 0}}, BodyDesc{.position = {1, 0, 0}}};
  one.bodies = {BodyDesc{.position = {5, 5, 5}}};
  expect_tree_matches_direct(coincident, 1e-12, "coincident");
  // The worst particle of a sparse set sits in the tail of the error
  // distribution whose 99th percentile is ~1e-3 on a Plummer sphere at
  // theta = 0.5: the bound is on the maximum, so it is set at 5e-3.
  expect_tree_matches_direct(line, 5e-3, "line");
  expect_tree_matches_direct(far, 5e-3, "far outlier");
  expect_tree_matches_direct(zero, 5e-3, "zero masses");
  expect_tree_matches_direct(two, 1e-12, "two");
  expect_tree_matches_direct(one, 0.0, "one");
  expect_tree_matches_direct(none, 0.0, "none");
  // Without softening, coincident particles ignore each other (no NaN).
  SceneDesc hard = coincident;
  hard.forces = {GravityDesc{.softening = 0.0}};
  auto sys = build_system(hard);
  sys->step();
  for (std::size_t i = 0; i < sys->store().size(); ++i) EXPECT_EQ(sys->store().component(Attr::Velocity, 0)[i], 0.0);
}

TEST(Gravity, SameBitsWithOneAndTwoThreads) {
  auto run = [](int threads) {
    SceneDesc s;
    s.system.threads = threads;
    s.system.dt = 0.01;
    s.forces.push_back(GravityDesc{.theta = 0.6});
    s.generators.push_back(PlummerDesc{.count = kReduced ? 3000 : 20000});
    auto sys = build_system(s);
    for (int k = 0; k < 3; ++k) sys->step();
    return std::make_pair(test::state_hash(sys->store()), sys->diagnostics().energy());
  };
  const auto one = run(1);
  EXPECT_EQ(run(2), one);
  EXPECT_EQ(run(3), one);
}

// Plummer sphere in equilibrium: virial ratio 1 at the start and after 10
// time units of leapfrog; energy conserved to 1e-3.
TEST(Gravity, PlummerStaysVirialisedAndConservesEnergy) {
  SceneDesc s;
  s.system.dt = 0.01;
  s.forces.push_back(GravityDesc{.softening = 0.01, .theta = 0.5});
  s.generators.push_back(PlummerDesc{.count = kReduced ? 2000 : 10000});
  auto sys = build_system(s);
  const Diagnostics d0 = sys->diagnostics();
  EXPECT_NEAR(2 * d0.kinetic / std::abs(d0.potential), 1.0, 0.05);
  const int steps = kReduced ? 100 : 1000;
  double worst = 0;
  for (int k = 0; k < steps; ++k) {
    sys->step();
    if (k % 50 == 49) worst = std::max(worst, std::abs(sys->diagnostics().energy() / d0.energy() - 1));
  }
  const Diagnostics d1 = sys->diagnostics();
  EXPECT_NEAR(2 * d1.kinetic / std::abs(d1.potential), 1.0, 0.05);
  EXPECT_LT(worst, 1e-3);
  std::printf("virial %.4f -> %.4f, max |dE/E| %.2e over t = %.1f\n", 2 * d0.kinetic / std::abs(d0.potential),
              2 * d1.kinetic / std::abs(d1.potential), worst, sys->time());
}

}  // namespace
}  // namespace partix
