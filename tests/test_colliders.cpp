#include <gtest/gtest.h>

#include <cmath>

#include "test_util.hpp"

namespace partix {
namespace {

ParticleStore one_particle(Vec3 x, Vec3 v, double radius = 0.0) {
  ParticleStore s;
  if (radius > 0) s.allocate(Attr::Radius);
  s.add(1);
  for (int c = 0; c < 3; ++c) {
    s.component(Attr::Position, c)[0] = x[c];
    s.component(Attr::Velocity, c)[0] = v[c];
  }
  if (radius > 0) s.scalar(Attr::Radius)[0] = radius;
  return s;
}

// Builds the colliders and resolves them once, as the collide phase does.
std::size_t resolve(std::initializer_list<ColliderDesc> descs, ParticleStore& s) {
  std::vector<std::unique_ptr<Collider>> built;
  for (const ColliderDesc& d : descs) built.push_back(d.build());
  return resolve_collisions(built, s);
}

Vec3 pos(const ParticleStore& s) {
  return {s.component(Attr::Position, 0)[0], s.component(Attr::Position, 1)[0], s.component(Attr::Position, 2)[0]};
}
Vec3 vel(const ParticleStore& s) {
  return {s.component(Attr::Velocity, 0)[0], s.component(Attr::Velocity, 1)[0], s.component(Attr::Velocity, 2)[0]};
}

TEST(Colliders, PlaneRestitutionReversesNormalVelocity) {
  for (double e : {0.0, 0.3, 1.0}) {
    ParticleStore s = one_particle({0.2, 0, -0.01}, {0.5, 0, -4.0});
    EXPECT_EQ(resolve({PlaneDesc{.restitution = e}}, s), 1u);
    EXPECT_DOUBLE_EQ(vel(s).z, 4.0 * e);
    EXPECT_DOUBLE_EQ(vel(s).x, 0.5);  // frictionless: tangential kept
    EXPECT_DOUBLE_EQ(pos(s).z, 0.0);
  }
}

TEST(Colliders, CoulombFrictionRemovesTangentialImpulse) {
  // Impulse mu (1 + e) |vn| = 0.2 * 1.5 * 4 = 1.2 taken from vt = 2.
  ParticleStore s = one_particle({0, 0, -0.01}, {2.0, 0, -4.0});
  resolve({PlaneDesc{.restitution = 0.5, .friction = 0.2}}, s);
  EXPECT_NEAR(vel(s).x, 0.8, 1e-14);
  EXPECT_NEAR(vel(s).z, 2.0, 1e-14);
  // Strong friction stops sliding but never reverses it.
  ParticleStore t = one_particle({0, 0, -0.01}, {0.1, 0, -4.0});
  resolve({PlaneDesc{.restitution = 0.5, .friction = 1.0}}, t);
  EXPECT_EQ(vel(t).x, 0.0);
}

TEST(Colliders, RadiusKeepsTheSurfaceOutside) {
  ParticleStore s = one_particle({0, 0, 0.05}, {0, 0, -1.0}, 0.1);
  resolve({PlaneDesc{.restitution = 1.0}}, s);
  EXPECT_DOUBLE_EQ(pos(s).z, 0.1);
  EXPECT_DOUBLE_EQ(vel(s).z, 1.0);
}

TEST(Colliders, BoxContainerAndObstacle) {
  ParticleStore in = one_particle({1.2, 0.0, -1.5}, {1.0, 0.0, -1.0});
  EXPECT_EQ(resolve({BoxDesc{.inside = true, .restitution = 1.0}}, in), 1u);
  EXPECT_EQ(pos(in), (Vec3{1.0, 0.0, -1.0}));
  EXPECT_EQ(vel(in), (Vec3{-1.0, 0.0, 1.0}));  // corner: both faces respond

  ParticleStore out = one_particle({0.9, 0.0, 0.0}, {-2.0, 0.0, 0.0});
  resolve({BoxDesc{.inside = false, .restitution = 0.5}}, out);
  EXPECT_DOUBLE_EQ(pos(out).x, 1.0);  // out through the nearest face
  EXPECT_DOUBLE_EQ(vel(out).x, 1.0);
}

// A ball dropped from height h with restitution e rebounds to e^2 h: checks
// the collide phase inside the full step, not only the response function.
TEST(Colliders, BouncingBallReboundHeight) {
  const double h = 1.0, e = 0.8, g = 9.81;
  SceneDesc s;
  s.system.dt = 1e-5;
  s.system.integrator = "leapfrog";
  s.bodies.push_back({.position = {0, 0, h}});
  s.forces.push_back(UniformFieldDesc{.g = {0, 0, -g}});
  s.colliders.push_back(PlaneDesc{.restitution = e});
  auto sys = build_system(s);
  bool bounced = false;
  double apex = 0.0;
  for (int k = 0; k < 100000; ++k) {
    sys->step();
    const double vz = sys->store().component(Attr::Velocity, 2)[0];
    if (vz > 0) bounced = true;
    if (bounced) apex = std::max(apex, sys->store().component(Attr::Position, 2)[0]);
    if (bounced && vz < 0) break;
  }
  EXPECT_NEAR(apex, e * e * h, 1e-3 * h);
}

}  // namespace
}  // namespace partix
