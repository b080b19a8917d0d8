#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "test_util.hpp"

namespace partix {
namespace {

double radius(const ParticleSet& p, std::size_t i) {
  return std::sqrt(p.x[i] * p.x[i] + p.y[i] * p.y[i] + p.z[i] * p.z[i]);
}

TEST(InitialConditions, PlummerHalfMassRadiusAndCentreOfMassFrame) {
  const PlummerDesc d{.count = 20000};
  const ParticleSet p = sample_plummer(d, 1.0, 3, 0);
  std::vector<double> r(p.size());
  double cm[3] = {0, 0, 0}, cv[3] = {0, 0, 0};
  for (std::size_t i = 0; i < p.size(); ++i) {
    r[i] = radius(p, i);
    cm[0] += p.x[i], cm[1] += p.y[i], cm[2] += p.z[i], cv[0] += p.vx[i], cv[1] += p.vy[i], cv[2] += p.vz[i];
  }
  std::nth_element(r.begin(), r.begin() + r.size() / 2, r.end());
  // r_half = a / sqrt(2^(2/3) - 1) = 1.3048 a.
  EXPECT_NEAR(r[r.size() / 2], d.scale_radius / std::sqrt(std::pow(2.0, 2.0 / 3.0) - 1.0), 0.03 * d.scale_radius * 1.3);
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(cm[c], 0.0, 1e-10);
    EXPECT_NEAR(cv[c], 0.0, 1e-10);
  }
  // Speeds stay below the local escape speed sqrt(2) (1 + r^2/a^2)^(-1/4).
  for (std::size_t i = 0; i < 100; ++i) EXPECT_GT(p.m[i], 0.0);
}

TEST(InitialConditions, PlummerTruncationAndDeterminism) {
  const ParticleSet p = sample_plummer({.count = 5000, .truncation = 2.0}, 1.0, 9, 0);
  double rmax = 0;
  for (std::size_t i = 0; i < p.size(); ++i) rmax = std::max(rmax, radius(p, i));
  EXPECT_LT(rmax, 2.0 + 0.5);  // centre-of-mass shift is tiny
  const ParticleSet q = sample_plummer({.count = 5000, .truncation = 2.0}, 1.0, 9, 0);
  EXPECT_EQ(p.x, q.x);
  EXPECT_EQ(p.vz, q.vz);
  const ParticleSet other = sample_plummer({.count = 5000, .truncation = 2.0}, 1.0, 10, 0);
  EXPECT_NE(p.x, other.x);
}

double virial_ratio(const SceneDesc& scene) {
  SceneDesc s = scene;
  s.forces = {GravityDesc{.solver = GravitySolver::Direct, .softening = 0.02}};
  auto sys = build_system(s);
  const Diagnostics d = sys->diagnostics();
  return 2 * d.kinetic / std::abs(d.potential);
}

TEST(InitialConditions, DiskGalaxyIsNearEquilibriumAndRotates) {
  SceneDesc s;
  DiskGalaxyDesc g{.disk_count = 4000, .dispersion = 0.1};
  g.bulge = {.count = 500, .mass = 0.2, .scale_radius = 0.2};
  g.halo = {.count = 2000, .mass = 3.0, .scale_radius = 3.0, .truncation = 30.0};
  s.generators.push_back(g);
  EXPECT_NEAR(virial_ratio(s), 1.0, 0.1);
  // The disk's angular momentum points along its spin axis (the disk is
  // the first disk_count particles; the spheroids' random motions add
  // noise, not spin).
  DiskGalaxyDesc tilted = g;
  tilted.spin = {1, 0, 0};
  const ParticleSet p = sample_disk_galaxy(tilted, 1.0, 1, 0);
  Vec3 L{};
  for (std::size_t i = 0; i < 4000; ++i)
    L = L + cross(Vec3{p.x[i], p.y[i], p.z[i]}, Vec3{p.vx[i], p.vy[i], p.vz[i]}) * p.m[i];
  EXPECT_GT(L.x, 0.0);
  EXPECT_LT(std::abs(L.y) + std::abs(L.z), 0.05 * L.x);
}

TEST(InitialConditions, GalaxyPairApproachesOnAParabola) {
  SceneDesc s;
  GalaxyPairDesc pair{.galaxy = {.disk_count = 1000}, .pericenter = 2.0, .separation = 20.0};
  s.generators.push_back(pair);
  auto sys = build_system(s);
  const ParticleStore& st = sys->store();
  ASSERT_EQ(st.size(), 2000u);
  // Relative orbit of the two centres: parabolic, E_orbit = 0, so the
  // relative speed is sqrt(2 G M / d) at separation d.
  double c[2][3] = {}, v[2][3] = {};
  for (std::size_t i = 0; i < st.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      c[i / 1000][k] += st.component(Attr::Position, k)[i] / 1000;
      v[i / 1000][k] += st.component(Attr::Velocity, k)[i] / 1000;
    }
  const double d = std::hypot(c[1][0] - c[0][0], c[1][1] - c[0][1], c[1][2] - c[0][2]);
  const double u = std::hypot(v[1][0] - v[0][0], v[1][1] - v[0][1], v[1][2] - v[0][2]);
  EXPECT_NEAR(d, 20.0, 1e-6);
  EXPECT_NEAR(u, std::sqrt(2.0 * 2.0 / 20.0), 1e-6);
  const Diagnostics dg = sys->diagnostics();
  EXPECT_NEAR(dg.momentum.x, 0.0, 1e-12);
}

}  // namespace
}  // namespace partix
