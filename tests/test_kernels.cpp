#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "partix/partix_scene.hpp"

namespace partix {
namespace {

struct Bench {
  ParticleStore store;
  std::vector<double> a;
  explicit Bench(std::size_t n, std::uint32_t seed = 1) {
    store.allocate(Attr::Mass);
    store.add(n);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (std::size_t i = 0; i < n; ++i) {
      for (int c = 0; c < 3; ++c) {
        store.component(Attr::Position, c)[i] = u(rng);
        store.component(Attr::Velocity, c)[i] = u(rng);
      }
      store.scalar(Attr::Mass)[i] = 1.0 + 0.5 * (u(rng) + 1.0);
    }
  }
  ForceState state() const { return {store, store.vec(Attr::Position), store.vec(Attr::Velocity), 0.0}; }
  const std::vector<double>& accel(const ForceKernel& k) {
    a.assign(store.vec_len(), 0.0);
    k.accumulate(state(), a.data());
    return a;
  }
  double& x(std::size_t i, int c) { return store.component(Attr::Position, c)[i]; }
  double ax(std::size_t i, int c) const { return a[c * store.stride() + i]; }
};

// Force = -grad(potential) checked by central differences on every
// coordinate: ties each kernel's accumulate() to its potential().
void expect_force_is_minus_gradient(Bench& b, const ForceKernel& k, double tol) {
  b.accel(k);
  const std::vector<double> a = b.a;
  const double h = 1e-6;
  for (std::size_t i = 0; i < b.store.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      const double x0 = b.x(i, c);
      b.x(i, c) = x0 + h;
      const double up = k.potential(b.state());
      b.x(i, c) = x0 - h;
      const double down = k.potential(b.state());
      b.x(i, c) = x0;
      const double force = -(up - down) / (2 * h);
      EXPECT_NEAR(a[c * b.store.stride() + i] * b.store.mass(i), force, tol * (1 + std::abs(force)))
          << "particle " << i << " component " << c;
    }
}

TEST(Kernels, UniformFieldIsG) {
  Bench b(10);
  UniformField k({.g = {1.0, -2.0, 3.0}});
  b.accel(k);
  for (std::size_t i = 0; i < 10; ++i) {
    EXPECT_EQ(b.ax(i, 0), 1.0);
    EXPECT_EQ(b.ax(i, 1), -2.0);
    EXPECT_EQ(b.ax(i, 2), 3.0);
  }
  expect_force_is_minus_gradient(b, k, 1e-7);
}

TEST(Kernels, SpringsForceIsMinusGradientAndObeysNewtonsThirdLaw) {
  Bench b(12);
  b.store.vec(Attr::Velocity)[0] = 0.0;
  std::vector<Spring> springs;
  for (std::uint32_t i = 0; i + 1 < 12; ++i) springs.push_back({i, i + 1, 0.3 + 0.05 * i, 10.0 + i, 0.0});
  springs.push_back({0, 11, 0.2, 5.0, 0.0});
  Springs k(springs);
  expect_force_is_minus_gradient(b, k, 1e-6);
  double total[3] = {0, 0, 0};
  for (std::size_t i = 0; i < 12; ++i)
    for (int c = 0; c < 3; ++c) total[c] += b.ax(i, c) * b.store.mass(i);
  for (double t : total) EXPECT_NEAR(t, 0.0, 1e-12);
}

TEST(Kernels, SpringDampingActsAlongTheAxisOnly) {
  ParticleStore s;
  s.add(2);
  s.component(Attr::Position, 0)[1] = 2.0;  // axis along x, at rest length
  s.component(Attr::Velocity, 0)[1] = 3.0;  // separating at 3
  s.component(Attr::Velocity, 1)[1] = 7.0;  // sliding sideways: no damping
  Springs k({{0, 1, 2.0, 100.0, 0.5}});
  std::vector<double> a(s.vec_len(), 0.0);
  k.accumulate({s, s.vec(Attr::Position), s.vec(Attr::Velocity), 0.0}, a.data());
  EXPECT_DOUBLE_EQ(a[0], 0.5 * 3.0);  // pulled toward 1 by kd * rate
  EXPECT_DOUBLE_EQ(a[1], -0.5 * 3.0);
  EXPECT_EQ(a[s.stride() + 1], 0.0);
}

TEST(Kernels, CentralAttractorIsNewtonAndItsPotential) {
  Bench b(20);
  CentralAttractor k({.gm = 2.5, .center = {0.1, 0.2, -0.3}});
  b.accel(k);
  for (std::size_t i = 0; i < 20; ++i) {
    const double d[3] = {b.x(i, 0) - 0.1, b.x(i, 1) - 0.2, b.x(i, 2) + 0.3};
    const double r = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(b.ax(i, c), -2.5 * d[c] / (r * r * r), 1e-12 * 2.5 / (r * r));
  }
  expect_force_is_minus_gradient(b, k, 1e-6);
}

TEST(Kernels, DragLinearAndQuadratic) {
  Bench b(8);
  Drag k({.linear = 0.3, .quadratic = 0.2});
  b.accel(k);
  const std::size_t st = b.store.stride();
  for (std::size_t i = 0; i < 8; ++i) {
    const double* v = b.store.vec(Attr::Velocity);
    const double speed = std::sqrt(v[i] * v[i] + v[st + i] * v[st + i] + v[2 * st + i] * v[2 * st + i]);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(b.ax(i, c), -(0.3 + 0.2 * speed) * v[c * st + i] / b.store.mass(i), 1e-14);
  }
}

TEST(Kernels, SpringsRemapOnRemoval) {
  Springs k({{0, 1, 1.0, 1.0, 0.0}, {1, 2, 1.0, 1.0, 0.0}, {2, 3, 1.0, 1.0, 0.0}});
  // Particle 1 removed: old indices 0, 2, 3 survive as 0, 1, 2.
  const std::uint32_t old_index[] = {0, 2, 3};
  k.on_reindex(old_index, 4);
  ASSERT_EQ(k.springs().size(), 1u);
  EXPECT_EQ(k.springs()[0].a, 1u);
  EXPECT_EQ(k.springs()[0].b, 2u);
}

}  // namespace
}  // namespace partix
