// Backward Euler and the kernels' Jacobians: products against finite
// differences, one step against a dense solve, full Newton against its own
// residual, pinned particles as constraints, and the refusals.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "integrator_scenes.hpp"
#include "test_util.hpp"

namespace partix {
namespace {

// Compares System::jacobian_product with central differences of the
// accelerations along (ux, uv), at the scene's initial state.
void check_jacobian(const SceneDesc& scene, double tol) {
  auto sys = build_system(scene);
  ParticleStore& st = sys->store();
  const std::size_t len = st.vec_len();
  std::vector<double> x(st.vec(Attr::Position), st.vec(Attr::Position) + len);
  std::vector<double> v(st.vec(Attr::Velocity), st.vec(Attr::Velocity) + len);
  std::vector<double> ux(len, 0.0), uv(len, 0.0), jp(len), ap(len), am(len), xp(len), xm(len), vp(len), vm(len);
  for (std::size_t i = 0; i < st.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      ux[c * st.stride() + i] = std::sin(1.0 + 3 * i + c);
      uv[c * st.stride() + i] = std::cos(2.0 + 5 * i + c);
    }
  sys->jacobian_product(x.data(), v.data(), 0.0, ux.data(), uv.data(), jp.data());
  const double eps = 1e-6;
  for (std::size_t k = 0; k < len; ++k) {
    xp[k] = x[k] + eps * ux[k], xm[k] = x[k] - eps * ux[k];
    vp[k] = v[k] + eps * uv[k], vm[k] = v[k] - eps * uv[k];
  }
  sys->accelerations(xp.data(), vp.data(), 0.0, ap.data());
  sys->accelerations(xm.data(), vm.data(), 0.0, am.data());
  double scale = 0.0;
  for (std::size_t k = 0; k < len; ++k) scale = std::max(scale, std::abs(jp[k]));
  ASSERT_GT(scale, 0.0);
  for (std::size_t k = 0; k < len; ++k) EXPECT_NEAR(jp[k], (ap[k] - am[k]) / (2 * eps), tol * scale) << "slot " << k;
}

TEST(Jacobian, SpringsStretchedMatchFiniteDifferences) {
  SceneDesc s;
  s.bodies.push_back({.position = {0, 0, 0}, .velocity = {0.3, -0.2, 0.1}});
  s.bodies.push_back({.position = {1.3, 0.2, -0.1}, .velocity = {-0.1, 0.4, 0.0}, .mass = 2.0});
  s.bodies.push_back({.position = {0.5, 1.4, 0.3}, .pinned = true});
  // Stretched (length > rest) and undamped in x: the exact Jacobian.
  s.forces.push_back(
      SpringsDesc{.stiffness = 7.0, .damping = 0.0, .rest_length = 0.8, .pairs = {{0, 1}, {1, 2}, {0, 2}}});
  check_jacobian(s, 1e-7);
  // Damping: its velocity derivative is exact; its position derivative is
  // the documented omission, so vary velocities only.
  s.forces[0] = SpringsDesc{.stiffness = 7.0, .damping = 0.9, .rest_length = 0.8, .pairs = {{0, 1}, {1, 2}}};
  for (auto& b : s.bodies) b.velocity = {0, 0, 0};
  check_jacobian(s, 1e-7);
}

TEST(Jacobian, DragUniformAndCentralMatchFiniteDifferences) {
  SceneDesc s;
  s.bodies.push_back({.position = {1.0, 0.5, -0.2}, .velocity = {0.3, -0.7, 0.2}});
  s.bodies.push_back({.position = {-0.4, 0.9, 0.6}, .velocity = {-1.1, 0.1, 0.5}, .mass = 3.0});
  s.forces.push_back(DragDesc{.linear = 0.4, .quadratic = 0.25});
  s.forces.push_back(UniformFieldDesc{.g = {0, 0, -9.81}});
  s.forces.push_back(CentralAttractorDesc{.gm = 2.0, .center = {0.1, 0, 0}, .softening = 0.0});
  check_jacobian(s, 1e-7);
  s.forces[2] = CentralAttractorDesc{.gm = 2.0, .center = {0.1, 0, 0}, .softening = 0.3};
  check_jacobian(s, 1e-7);
}

// Solves the tridiagonal system (sub, diag, sup) u = rhs (Thomas algorithm).
std::vector<double> tridiagonal(double sub, double diag, double sup, std::vector<double> rhs) {
  const std::size_t n = rhs.size();
  std::vector<double> c(n), u(n);
  double d = diag;
  c[0] = sup / d;
  rhs[0] /= d;
  for (std::size_t k = 1; k < n; ++k) {
    d = diag - sub * c[k - 1];
    c[k] = sup / d;
    rhs[k] = (rhs[k] - sub * rhs[k - 1]) / d;
  }
  u[n - 1] = rhs[n - 1];
  for (std::size_t k = n - 1; k-- > 0;) u[k] = rhs[k] - c[k] * u[k + 1];
  return u;
}

TEST(BackwardEuler, OneStepOfTheChainMatchesADirectSolve) {
  // Along the chain the springs are linear, f = K (x - rest) with K the
  // tridiagonal ks (1, -2, 1), so one step is (M - h^2 K) v1 = M v0 + h f0,
  // x1 = x0 + h v1: solve it directly.
  const double h = 0.05, ks = test::kChainKs, m = test::kChainMass;
  auto sys = build_system(test::stiff_chain_scene("backward-euler", h, 1e-2));
  const int n = test::kChainMasses;
  const ParticleStore& st = sys->store();
  std::vector<double> x0(n), rhs(n);
  for (int k = 0; k < n; ++k) x0[k] = st.component(Attr::Position, 0)[k + 1] - 0.1 * (k + 1);
  for (int k = 0; k < n; ++k)
    rhs[k] = h * ks * ((k > 0 ? x0[k - 1] : 0.0) - 2.0 * x0[k] + (k + 1 < n ? x0[k + 1] : 0.0));
  const std::vector<double> v1 = tridiagonal(-h * h * ks, m + 2.0 * h * h * ks, -h * h * ks, rhs);
  double vmax = 0.0;
  for (double v : v1) vmax = std::max(vmax, std::abs(v));
  sys->step();
  for (int k = 0; k < n; ++k) {
    EXPECT_NEAR(st.component(Attr::Velocity, 0)[k + 1], v1[k], 1e-9 * vmax);
    EXPECT_NEAR(st.component(Attr::Position, 0)[k + 1] - 0.1 * (k + 1), x0[k] + h * v1[k], 1e-12);
  }
  EXPECT_EQ(st.component(Attr::Position, 0)[0], 0.0);  // the walls hold
  EXPECT_EQ(st.component(Attr::Velocity, 0)[n + 1], 0.0);
}

// max |v1 - v0 - h a(x1, v1)| / max |v1 - v0| after one step: backward
// Euler's own equation.
double residual(const std::string& mode_name, SceneDesc s) {
  s.system.integrator_options.implicit.newton = mode_name == "full" ? NewtonMode::Full : NewtonMode::Linearised;
  auto sys = build_system(s);
  const ParticleStore& st = sys->store();
  const std::size_t len = st.vec_len();
  std::vector<double> v0(st.vec(Attr::Velocity), st.vec(Attr::Velocity) + len);
  sys->step();
  sys->ensure_accelerations();
  double r = 0.0, scale = 0.0;
  for (std::size_t k = 0; k < len; ++k) {
    const double dv = st.vec(Attr::Velocity)[k] - v0[k];
    r = std::max(r, std::abs(dv - s.system.dt * st.vec(Attr::Acceleration)[k]));
    scale = std::max(scale, std::abs(dv));
  }
  return r / scale;
}

TEST(BackwardEuler, FullNewtonSolvesTheNonlinearStep) {
  // Kepler at e = 0.5 from pericentre: nonlinear, h^2 * 2GM/r^3 = 0.0016.
  const SceneDesc kepler = test::kepler_scene("backward-euler", 0.01, 0.5);
  EXPECT_LT(residual("full", kepler), 1e-9);
  EXPECT_GT(residual("linearised", kepler), 1e-6);  // one linearised solve is not the exact step
  // A draped cloth: large rotations, compressed bending springs.
  SceneDesc cloth;
  cloth.system.dt = 1.0 / 60;
  cloth.system.integrator = "backward-euler";
  cloth.system.uniform_mass = 0.005;
  cloth.generators.push_back(ClothDesc{.count = 8, .stiffness = 5000, .shear_stiffness = 500, .bend_stiffness = 50});
  cloth.forces.push_back(UniformFieldDesc{});
  EXPECT_LT(residual("full", cloth), 1e-8);
}

TEST(BackwardEuler, ClothWithLargeStepsKeepsPinsAndStaysBounded) {
  SceneDesc s;
  s.system.dt = 1.0 / 60;
  s.system.integrator = "backward-euler";
  s.system.uniform_mass = 0.005;
  s.generators.push_back(
      ClothDesc{.count = 12, .stiffness = 5000, .shear_stiffness = 500, .bend_stiffness = 50, .damping = 2.0});
  s.forces.push_back(UniformFieldDesc{});
  auto sys = build_system(s);
  const ParticleStore& st = sys->store();
  const std::size_t a = 11 * 12, b = 11 * 12 + 11;  // the pinned corners
  ASSERT_TRUE(st.flags(Attr::Pinned)[a] && st.flags(Attr::Pinned)[b]);
  const double xa = st.component(Attr::Position, 0)[a], yb = st.component(Attr::Position, 1)[b];
  for (int k = 0; k < 120; ++k) sys->step();  // 2 s, 60x leapfrog's limit
  EXPECT_EQ(st.component(Attr::Position, 0)[a], xa);
  EXPECT_EQ(st.component(Attr::Position, 1)[b], yb);
  EXPECT_EQ(st.component(Attr::Position, 2)[a], 0.0);
  // A 1 m cloth hung from one edge's corners hangs at most ~1.5 m below it
  // (the diagonal, plus stretch); it must not fly apart.
  for (std::size_t i = 0; i < st.size(); ++i) {
    EXPECT_GT(st.component(Attr::Position, 2)[i], -1.6);
    EXPECT_LE(st.component(Attr::Position, 2)[i], 1e-9);
  }
  const StepCounters c = sys->counters();
  EXPECT_EQ(c.newton_iterations, 120);
  EXPECT_EQ(c.cg_unconverged, 0);
}

class NoJacobian final : public ForceKernel {
 public:
  std::string_view name() const override { return "mystery_field"; }
  void accumulate(const ForceState&, double*) const override {}
};

TEST(BackwardEuler, KernelWithoutJacobianIsRefusedByName) {
  auto sys = build_system(test::kepler_scene("backward-euler", 0.01, 0.5));
  try {
    sys->add_kernel(std::make_unique<NoJacobian>());
    FAIL() << "expected SceneError";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("force kernel 'mystery_field' cannot supply a Jacobian"), std::string::npos)
        << e.what();
  }
  // Other methods do not care.
  auto ok = build_system(test::kepler_scene("rk4", 0.01, 0.5));
  EXPECT_NO_THROW(ok->add_kernel(std::make_unique<NoJacobian>()));
  EXPECT_EQ(ok->missing_jacobian(), "mystery_field");
}

TEST(BackwardEuler, IndefiniteNewtonMatrixAndNonConvergenceAreErrors) {
  // Circular orbit, h^2 * 2GM/r^3 = 2 > 1: M - h^2 K_x is indefinite.
  auto sys = build_system(test::kepler_scene("backward-euler", 1.0, 0.0));
  EXPECT_THROW(sys->step(), SolverError);
  SceneDesc s = test::kepler_scene("backward-euler", 0.01, 0.5);
  s.system.integrator_options.implicit = {.newton = NewtonMode::Full, .newton_tol = 1e-15, .newton_max_iterations = 1};
  auto capped = build_system(s);
  EXPECT_THROW(capped->step(), SolverError);
}

}  // namespace
}  // namespace partix

namespace partix {
namespace {

// Large enough (4900 particles, 14,700 components) that the vector
// algebra, the CG dot products and the Jacobian products are split over
// tasks: the bits must not depend on the thread count.
TEST(IntegratorDeterminism, BackwardEulerAndDopri5SameBitsAcrossThreadCounts) {
  for (const char* m : {"backward-euler", "dopri5"}) {
    std::uint64_t hash[2] = {0, 0};
    const int threads[2] = {1, 3};
    for (int k = 0; k < 2; ++k) {
      SceneDesc s;
      s.system.dt = 1.0 / 240;
      s.system.integrator = m;
      s.system.threads = threads[k];
      s.system.uniform_mass = 0.005;
      s.generators.push_back(
          ClothDesc{.count = 70, .stiffness = 500, .shear_stiffness = 50, .bend_stiffness = 5, .damping = 0.5});
      s.forces.push_back(UniformFieldDesc{});
      s.forces.push_back(DragDesc{.linear = 0.01, .quadratic = 0.001});
      auto sys = build_system(s);
      for (int n = 0; n < 3; ++n) sys->step();
      hash[k] = test::state_hash(sys->store());
    }
    EXPECT_EQ(hash[0], hash[1]) << m;
  }
}

}  // namespace
}  // namespace partix
