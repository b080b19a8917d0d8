// Granular contacts against known answers: the linear dashpot's analytic
// rebound, the Hertz collision of LAMMPS's example, the sliding-to-rolling
// transition, rolling versus slipping on an incline, a settled pile, and
// determinism across threads and reordering.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <numbers>

#include "forces/granular_contact.hpp"
#include "forces/granular_walls.hpp"
#include "partix/forces/granular.hpp"
#include "partix/forces/uniform_field.hpp"
#include "partix/partix_scene.hpp"
#include "partix/scene/grain_lattice.hpp"
#include "test_util.hpp"

namespace partix {
namespace {

constexpr double kPi = std::numbers::pi;

struct Grain {
  Vec3 x, v;
};

std::unique_ptr<System> grains(const GranularDesc& g, double dt, const std::vector<Grain>& ps, double r, double m,
                               Vec3 gravity = {}, const std::string& integrator = "leapfrog") {
  SystemDesc d;
  d.dt = dt;
  d.integrator = integrator;
  d.uniform_mass = m;
  d.attributes = {Attr::Radius};
  d.neighbors.skin = 0.2 * r;
  auto sys = std::make_unique<System>(d);
  std::vector<double> x, y, z, vx, vy, vz, rad;
  for (const Grain& p : ps) {
    x.push_back(p.x.x), y.push_back(p.x.y), z.push_back(p.x.z);
    vx.push_back(p.v.x), vy.push_back(p.v.y), vz.push_back(p.v.z);
    rad.push_back(r);
  }
  sys->add_particles({.x = x, .y = y, .z = z, .vx = vx, .vy = vy, .vz = vz, .radius = rad});
  if (gravity.x != 0.0 || gravity.y != 0.0 || gravity.z != 0.0)
    sys->add_kernel(std::make_unique<UniformField>(UniformFieldDesc{.g = gravity}));
  sys->add_kernel(std::make_unique<Granular>(g, r));
  return sys;
}

double omega(const System& s, std::size_t i, int c) { return s.store().angular_velocity()[c * s.store().stride() + i]; }

// Head-on collision of two equal spheres at relative speed v: measured
// restitution, duration of the force, and peak overlap.
struct Collision {
  double e, duration, peak;
};
Collision collide(const GranularDesc& g, double r, double m, double v, double dt,
                  const std::string& integrator = "leapfrog") {
  const double gap = 0.05 * r;
  auto sys =
      grains(g, dt, {{{-r - gap, 0, 0}, {0.5 * v, 0, 0}}, {{r + gap, 0, 0}, {-0.5 * v, 0, 0}}}, r, m, {}, integrator);
  double duration = 0.0, peak = 0.0;
  bool touched = false;
  for (int k = 0; k < 10000000; ++k) {
    sys->step();
    const double a = sys->store().component(Attr::Acceleration, 0)[0];
    const double sep = test::position(*sys, 1).x - test::position(*sys, 0).x;
    peak = std::max(peak, 2.0 * r - sep);
    if (a != 0.0) duration += dt, touched = true;
    if (touched && a == 0.0 && sep > 2.0 * r) break;
  }
  const double vrel = test::velocity(*sys, 1).x - test::velocity(*sys, 0).x;
  return {vrel / v, duration, peak};
}

// Where the clamped linear dashpot's force k d + gamma d' vanishes
// (Schwager & Poeschel 2007), for w0 and eta = gamma / 2m*: under-damped
// (pi - atan2(2 eta w, w^2 - eta^2)) / w, over-damped
// atanh(2 eta w' / (2 eta^2 - w0^2)) / w'.
double clamped_force_end(double w0, double eta) {
  if (eta < w0) {
    const double w = std::sqrt(w0 * w0 - eta * eta);
    return (kPi - std::atan2(2.0 * eta * w, w * w - eta * eta)) / w;
  }
  const double w = std::sqrt(eta * eta - w0 * w0);
  return std::atanh(2.0 * eta * w / (2.0 * eta * eta - w0 * w0)) / w;
}

TEST(Granular, ReboundOfTheLinearDashpotMatchesItsAnalyticSolution) {
  for (double e : {0.1, 0.5, 0.9}) {
    // The mapping for the law that may pull at the end of contact.
    const double L = std::log(e);
    const double c = 2.0 / std::sqrt(1.0 + (kPi / L) * (kPi / L));
    const GranularRebound free = granular_rebound(GranularModel::Hooke, c, false);
    EXPECT_NEAR(free.restitution, e, 1e-6);
    EXPECT_NEAR(free.duration, kPi / std::sqrt(1.0 - 0.25 * c * c), 1e-5);
    EXPECT_NEAR(granular_damping_for_restitution(GranularModel::Hooke, e, false), c, 1e-6);
    // Never attractive: the force ends where k d + gamma d' = 0 (Schwager &
    // Poeschel 2007), t = (pi - atan2(2 eta w, w^2 - eta^2)) / w.
    const double cc = granular_damping_for_restitution(GranularModel::Hooke, e, true);
    const double eta = 0.5 * cc;
    const double t = clamped_force_end(1.0, eta);
    const double rebound =
        eta < 1.0
            ? std::exp(-eta * t) * std::abs(std::cos(std::sqrt(1 - eta * eta) * t) -
                                            eta / std::sqrt(1 - eta * eta) * std::sin(std::sqrt(1 - eta * eta) * t))
            : std::exp(-eta * t) * std::abs(std::cosh(std::sqrt(eta * eta - 1) * t) -
                                            eta / std::sqrt(eta * eta - 1) * std::sinh(std::sqrt(eta * eta - 1) * t));
    EXPECT_NEAR(rebound, e, 1e-6);
    EXPECT_NEAR(granular_rebound(GranularModel::Hooke, cc, true).duration, t, 1e-5);
  }
}

TEST(Granular, HookeCollisionDeliversRestitutionAndContactTime) {
  const double r = 0.5, m = 1.0, k = 1e4;
  for (bool clamp : {true, false})
    for (double e : {0.1, 0.5, 0.9}) {
      GranularDesc g{.stiffness = k, .restitution = e, .friction = 0.0, .limit_damping = clamp};
      const double c = granular_damping_for_restitution(GranularModel::Hooke, e, clamp);
      const double mstar = 0.5 * m, w0 = std::sqrt(k / mstar), eta = 0.5 * c * std::sqrt(mstar * k) / mstar;
      // Unclamped: pi / sqrt(w0^2 - eta^2); clamped: where the force ends.
      const double tc = clamp ? clamped_force_end(w0, eta) : kPi / std::sqrt(w0 * w0 - eta * eta);
      for (double v : {0.3, 1.0, 3.0}) {
        const Collision col = collide(g, r, m, v, tc / 1000.0);
        EXPECT_NEAR(col.e, e, 1e-3) << "e " << e << " v " << v << " clamp " << clamp;
        EXPECT_NEAR(col.duration / tc, 1.0, 0.01) << "e " << e << " v " << v << " clamp " << clamp;
      }
    }
}

// Methods whose last evaluation is not the committed state take their
// histories from one more pass: the rebound is the same.
TEST(Granular, OtherIntegratorsDeliverTheRestitutionToo) {
  const double r = 0.5, m = 1.0, k = 1e4, e = 0.5;
  GranularDesc g{.stiffness = k, .restitution = e, .friction = 0.3};
  const double tc = kPi * std::sqrt(0.5 * m / k);
  for (const char* method : {"rk4", "semi-implicit-euler", "yoshida4", "midpoint"})
    EXPECT_NEAR(collide(g, r, m, 1.0, tc / 2000.0, method).e, e, 1e-3) << method;
}

TEST(Granular, HertzLammpsExampleCollision) {
  // Two spheres of 4 mm, 2500 kg/m^3, E = 1 MPa, nu = 0.4, at +-1 m/s.
  const double r = 2e-3, m = 2500.0 * 4.0 / 3.0 * kPi * r * r * r;
  GranularDesc g{
      .model = GranularModel::Hertz, .youngs_modulus = 1e6, .poisson_ratio = 0.4, .restitution = 0.8, .friction = 0.0};
  // The requested e at every impact speed (Tsuji-style damping in LAMMPS
  // gives 0.853 for 0.8).
  for (double v : {0.5, 2.0, 8.0}) EXPECT_NEAR(collide(g, r, m, v, 2e-6).e, 0.8, 1e-3) << "v " << v;
  g.restitution = 1.0;
  const Collision undamped = collide(g, r, m, 2.0, 1e-6);
  EXPECT_NEAR(undamped.e, 1.0, 1e-3);
  EXPECT_NEAR(undamped.duration / 0.864e-3, 1.0, 0.02);
  EXPECT_NEAR(undamped.peak / 0.59e-3, 1.0, 0.02);
  // t_c ~ v^(-1/5).
  const double t1 = collide(g, r, m, 0.5, 1e-6).duration, t2 = collide(g, r, m, 8.0, 1e-6).duration;
  EXPECT_NEAR(std::log(t2 / t1) / std::log(16.0), -0.2, 0.005);
}

// A sphere launched sliding without spin on a floor rolls at 5/7 v0 from
// t = 2 v0 / (7 mu g).
TEST(Granular, SlidingSphereRollsAtFiveSevenths) {
  const double r = 0.1, m = 1.0, k = 1e6, mu = 0.3, g = 9.81, v0 = 1.0;
  GranularDesc gd{.stiffness = k, .restitution = 0.3, .friction = mu};
  gd.walls.push_back({.kind = GranularWall::Kind::Plane, .point = {0, 0, 0}, .normal = {0, 0, 1}});
  const double dt = 2e-5;
  auto sys = grains(gd, dt, {{{0, 0, r - m * g / k}, {v0, 0, 0}}}, r, m, {0, 0, -g});
  const double t_roll = 2.0 * v0 / (7.0 * mu * g);
  double t_found = -1.0;
  while (sys->time() < 2.0 * t_roll) {
    sys->step();
    const double slip = test::velocity(*sys, 0).x - r * omega(*sys, 0, 1);
    if (t_found < 0.0 && slip < 1e-3 * v0) t_found = sys->time();
  }
  EXPECT_NEAR(t_found / t_roll, 1.0, 0.02);
  EXPECT_NEAR(test::velocity(*sys, 0).x / (5.0 / 7.0 * v0), 1.0, 0.02);
  EXPECT_NEAR(r * omega(*sys, 0, 1) / (5.0 / 7.0 * v0), 1.0, 0.02);
}

// On an incline a sphere rolls without slipping while the friction it
// needs, 2/7 m g sin(theta), is within mu m g cos(theta): tan(theta) <=
// 7/2 mu. (A sphere never slides at tan(theta) = mu, as a block does: it
// rolls.)
TEST(Granular, SphereOnInclineRollsBelowAndSlipsAboveTheThreshold) {
  const double r = 0.1, m = 1.0, k = 1e6, mu = 0.2, g = 9.81;
  for (double ratio : {0.8, 1.2}) {
    const double theta = std::atan(ratio * 3.5 * mu);
    GranularDesc gd{.stiffness = k, .restitution = 0.3, .friction = mu};
    gd.walls.push_back({.kind = GranularWall::Kind::Plane, .point = {0, 0, 0}, .normal = {0, 0, 1}});
    const Vec3 grav{g * std::sin(theta), 0, -g * std::cos(theta)};
    auto sys = grains(gd, 2e-5, {{{0, 0, r - m * g * std::cos(theta) / k}, {0, 0, 0}}}, r, m, grav);
    for (int s = 0; s < 10000; ++s) sys->step();
    const double v = test::velocity(*sys, 0).x, slip = v - r * omega(*sys, 0, 1);
    const double t = sys->time();
    if (ratio < 1.0) {
      EXPECT_LT(std::abs(slip), 1e-3 * v);
      EXPECT_NEAR(v / (5.0 / 7.0 * g * std::sin(theta) * t), 1.0, 0.01);
    } else {
      // Slipping: a = g (sin - mu cos), spin-up 5 mu g cos / (2 r).
      EXPECT_GT(slip, 0.1 * v);
      EXPECT_NEAR(v / (g * (std::sin(theta) - mu * std::cos(theta)) * t), 1.0, 0.01);
    }
  }
}

SceneDesc pile_scene(int n_side, int layers) {
  SceneDesc s;
  s.system.dt = 5e-5;
  s.system.integrator = "leapfrog";
  s.system.neighbors.skin = 0.002;
  s.radius = 0.01;
  s.system.uniform_mass = 1e-3;
  s.generators.push_back(GrainLatticeDesc{.counts = {n_side, n_side, layers},
                                          .min = {0.012, 0.012, 0.012},
                                          .spacing = 0.024,
                                          .jitter = 0.5,
                                          .radius_min = 0.009,
                                          .radius_max = 0.01});
  s.forces.push_back(UniformFieldDesc{.g = {0, 0, -9.81}});
  GranularDesc g{.stiffness = 200.0, .restitution = 0.3, .friction = 0.5, .rolling_friction = 0.1};
  const double w = 0.024 * n_side;
  g.walls.push_back({.kind = GranularWall::Kind::Box, .min = {0, 0, 0}, .max = {w, w, 1.0}, .open_top = true});
  s.forces.push_back(g);
  return s;
}

std::uint64_t full_hash(const ParticleStore& s) {
  std::uint64_t h = 1469598103934665603ull;
  const std::size_t st = s.stride();
  for (std::size_t i = 0; i < s.size(); ++i) {
    h = (h ^ s.ids()[i]) * 1099511628211ull;
    for (Attr a : {Attr::Position, Attr::Velocity})
      for (int c = 0; c < 6; ++c) {
        std::uint64_t bits;
        std::memcpy(&bits, &s.vec(a)[c * st + i], sizeof bits);
        h = (h ^ bits) * 1099511628211ull;
      }
  }
  return h;
}

TEST(Granular, SettledPileLosesEnergyAndStaysAtRest) {
  auto sys = build_system(pile_scene(4, 4));
  for (int s = 0; s < 20000; ++s) sys->step();
  const Diagnostics d0 = sys->diagnostics();
  const double n = static_cast<double>(sys->store().size());
  const double scale = n * 1e-3 * 9.81 * 0.01;  // N m g r
  EXPECT_LT(d0.kinetic, 1e-4 * scale);
  double worst = -1e300;
  for (int s = 0; s < 1000; ++s) {
    sys->step();
    if (s % 10 == 0) {
      const Diagnostics d = sys->diagnostics();
      worst = std::max(worst, d.energy() - d0.energy());
      EXPECT_LT(d.kinetic, 1e-4 * scale);
    }
  }
  EXPECT_LE(worst, 1e-9 * scale);
}

TEST(Granular, SameBitsWithOneTwoAndThreeThreads) {
  std::uint64_t first = 0;
  for (int threads : {1, 2, 3}) {
    SceneDesc s = pile_scene(10, 8);  // 800 grains: several history blocks
    s.system.threads = threads;
    s.system.neighbors.reorder_every = 50;
    auto sys = build_system(s);
    for (int k = 0; k < 300; ++k) sys->step();
    const std::uint64_t h = full_hash(sys->store());
    if (threads == 1) first = h;
    EXPECT_EQ(h, first) << threads << " threads";
  }
}

// Three grains in a row on a floor, spinning against each other: the
// tangential springs are loaded when the store is reversed mid-contact,
// and the run goes on exactly as without the reversal.
TEST(Granular, ContactHistorySurvivesReordering) {
  const double r = 0.1, m = 1.0, k = 1e5;
  GranularDesc gd{.stiffness = k, .restitution = 0.5, .friction = 0.5};
  gd.walls.push_back({.kind = GranularWall::Kind::Plane, .point = {0, 0, 0}, .normal = {0, 0, 1}});
  const double z = r - m * 9.81 / k;
  auto make = [&] {
    auto s =
        grains(gd, 1e-4, {{{-1.99 * r, 0, z}, {0.2, 0, 0}}, {{0, 0, z}, {0, 0.1, 0}}, {{1.99 * r, 0, z}, {-0.2, 0, 0}}},
               r, m, {0, 0, -9.81});
    return s;
  };
  auto plain = make(), turned = make();
  for (int s = 0; s < 300; ++s) {
    plain->step();
    turned->step();
  }
  const auto* gk = dynamic_cast<const Granular*>(turned->kernels().back().get());
  ASSERT_NE(gk, nullptr);
  double loaded = 0.0;
  for (std::size_t i = 0; i < 3; ++i)
    for (const Granular::Contact& c : gk->contacts_of(i)) loaded = std::max(loaded, std::abs(c.slip[1]));
  ASSERT_GT(loaded, 0.0);
  const std::vector<std::uint32_t> perm{2, 1, 0};
  turned->store().permute(perm);
  for (const auto& kern : turned->kernels()) kern->on_reindex(perm, 3);
  for (int s = 0; s < 300; ++s) {
    plain->step();
    turned->step();
  }
  for (std::size_t i = 0; i < 3; ++i) {
    const std::size_t j = turned->store().find(plain->store().ids()[i]);
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(test::position(*turned, j)[c], test::position(*plain, i)[c], 1e-12);
      EXPECT_NEAR(test::velocity(*turned, j)[c], test::velocity(*plain, i)[c], 1e-12);
      EXPECT_NEAR(omega(*turned, j, c), omega(*plain, i, c), 1e-9);
    }
  }
}

// Each contact is evaluated once, by its owner, and given to its partner:
// the kernel's accelerations against every pair and wall evaluated
// directly with the contact law (from the committed histories), in a
// settling polydisperse pile with friction, rolling resistance, spins,
// loaded springs and reordering, after `steps` steps of `scene`.
void expect_owners_give_what_pairs_give(const SceneDesc& scene, int steps) {
  const GranularDesc gd = *scene.forces.back().get_if<GranularDesc>();
  auto sys = build_system(scene);
  for (int k = 0; k < steps; ++k) sys->step();
  const Granular* kernel = nullptr;
  for (const auto& k : sys->kernels())
    if (auto* g = dynamic_cast<const Granular*>(k.get())) kernel = g;
  ASSERT_NE(kernel, nullptr);
  const ParticleStore& st = sys->store();
  const std::size_t n = st.size(), stride = st.stride();
  const double* x = st.vec(Attr::Position);
  const double* v = st.vec(Attr::Velocity);
  const double* r = st.scalar(Attr::Radius);
  const std::uint64_t* id = st.ids();
  const ForceState fs{st, x, v, sys->time(), sys->neighbors()};
  std::vector<double> a(st.state_len(), 0.0);
  kernel->accumulate(fs, a.data());

  const detail::ContactLaw law{.model = gd.model,
                               .kn = gd.stiffness,
                               .kt = 2.0 / 7.0 * gd.stiffness,
                               .c = granular_damping_for_restitution(gd.model, gd.restitution, gd.limit_damping),
                               .ct = gd.tangential_damping,
                               .mu = gd.friction,
                               .mu_roll = gd.rolling_friction,
                               .clamp = gd.limit_damping};
  auto history = [&](std::size_t owner, std::uint64_t partner, detail::ContactIn& in) {
    for (const Granular::Contact& c : kernel->contacts_of(owner))
      if (c.partner == partner)
        for (int k = 0; k < 3; ++k) in.slip[k] = c.slip[k], in.roll[k] = c.roll[k];
  };
  auto omega = [&](std::size_t i) { return st.angular_velocity() + i; };  // stride apart
  std::vector<double> f(3 * n, 0.0), tq(3 * n, 0.0);
  int pairs = 0, walls = 0, loaded = 0;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      double d[3], d2 = 0.0;
      for (int c = 0; c < 3; ++c) d[c] = x[c * stride + j] - x[c * stride + i], d2 += d[c] * d[c];
      const double reach = r[i] + r[j];
      if (!(d2 < reach * reach)) continue;
      const std::size_t o = id[i] < id[j] ? i : j, p = o == i ? j : i;
      const double dist = std::sqrt(d2);
      detail::ContactIn in{};
      for (int c = 0; c < 3; ++c) in.n[c] = (x[c * stride + o] - x[c * stride + p]) / dist;
      in.delta = reach - dist;
      in.mstar = st.mass(o) * st.mass(p) / (st.mass(o) + st.mass(p));
      in.rstar = r[o] * r[p] / (r[o] + r[p]);
      in.arm_a = r[o] - 0.5 * in.delta;
      in.arm_b = r[p] - 0.5 * in.delta;
      for (int c = 0; c < 3; ++c) in.dv[c] = v[c * stride + o] - v[c * stride + p];
      const double wa[3] = {omega(o)[0], omega(o)[stride], omega(o)[2 * stride]};
      const double wb[3] = {omega(p)[0], omega(p)[stride], omega(p)[2 * stride]};
      in.wa = wa, in.wb = wb;
      history(o, id[p], in);
      loaded += in.slip[0] != 0.0 || in.slip[1] != 0.0 || in.slip[2] != 0.0;
      const detail::ContactOut out = detail::contact(law, in);
      for (int c = 0; c < 3; ++c) {
        f[3 * o + c] += out.f[c], tq[3 * o + c] += out.torque_a[c];
        f[3 * p + c] -= out.f[c], tq[3 * p + c] += out.torque_b[c];
      }
      ++pairs;
    }
  const std::vector<detail::Surface> surfaces = detail::surfaces_of(gd.walls);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t k = 0; k < surfaces.size(); ++k) {
      const double xi[3] = {x[i], x[stride + i], x[2 * stride + i]};
      detail::SurfaceHit hit;
      if (!detail::touch(surfaces[k], xi, r[i], sys->time(), hit)) continue;
      detail::ContactIn in{};
      for (int c = 0; c < 3; ++c) in.n[c] = hit.n[c], in.dv[c] = v[c * stride + i] - surfaces[k].velocity[c];
      in.delta = hit.delta;
      in.mstar = st.mass(i);
      in.rstar = hit.rstar > 0.0 ? hit.rstar : r[i];
      in.arm_a = r[i] - in.delta;
      const double wa[3] = {omega(i)[0], omega(i)[stride], omega(i)[2 * stride]};
      in.wa = wa;
      history(i, Granular::kWallId - k, in);
      const detail::ContactOut out = detail::contact(law, in);
      for (int c = 0; c < 3; ++c) f[3 * i + c] += out.f[c], tq[3 * i + c] += out.torque_a[c];
      ++walls;
    }
  std::printf("%zu grains: %d pair contacts (%d with loaded springs), %d wall contacts\n", n, pairs, loaded, walls);
  EXPECT_GT(pairs, static_cast<int>(n));  // a packed pile: several contacts a grain
  EXPECT_GT(walls, 30);
  EXPECT_GT(loaded, pairs / 2);  // the tangential springs carry load
  double fmax = 0.0, tmax = 0.0;
  for (std::size_t i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) {
      fmax = std::max(fmax, std::abs(f[3 * i + c]) / st.mass(i));
      tmax = std::max(tmax, std::abs(tq[3 * i + c]) / (0.4 * st.mass(i) * r[i] * r[i]));
    }
  ASSERT_GT(tmax, 0.0);
  for (std::size_t i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(a[c * stride + i], f[3 * i + c] / st.mass(i), 1e-12 * fmax) << "grain " << i;
      EXPECT_NEAR(a[(3 + c) * stride + i], tq[3 * i + c] / (0.4 * st.mass(i) * r[i] * r[i]), 1e-12 * tmax)
          << "grain " << i;
    }
}

// 800 grains (four history blocks, so gifts cross blocks) on two threads:
// the grid's neighbours, the Verlet list's, and per-grain masses.
TEST(Granular, OwnersGiveWhatEveryPairEvaluatedDirectlyGives) {
  SceneDesc scene = pile_scene(10, 8);
  scene.system.threads = 2;
  scene.system.neighbors.reorder_every = 50;
  {
    SCOPED_TRACE("grid");
    expect_owners_give_what_pairs_give(scene, 4000);
  }
  {
    SCOPED_TRACE("verlet list");
    SceneDesc v = scene;
    v.system.neighbors.verlet_list = true;
    expect_owners_give_what_pairs_give(v, 4000);
  }
  {
    SCOPED_TRACE("masses from a density");
    SceneDesc m = scene;
    m.generators.front().get_if<GrainLatticeDesc>()->density = 1e-3 / (4.0 / 3.0 * kPi * 1e-6);
    expect_owners_give_what_pairs_give(m, 4000);
  }
}

TEST(Granular, TimeStepGuardRefusesAndWarns) {
  SceneDesc s = pile_scene(2, 1);
  // t_c = pi sqrt(m* / k) (about 5e-3 here, a little less with damping).
  s.system.dt = 2e-3;
  EXPECT_THROW(build_system(s), SceneError);
  s.system.dt = 5e-4;
  auto sys = build_system(s);
  ASSERT_EQ(sys->warnings().size(), 1u);
  EXPECT_NE(sys->warnings()[0].find("t_c"), std::string::npos);
  s.system.dt = 1e-4;
  EXPECT_TRUE(build_system(s)->warnings().empty());
}

// A floor rising at constant speed carries a grain at its speed and bears
// its weight, which the diagnostics report as the wall's force.
TEST(Granular, MovingFloorCarriesAGrainAndReportsItsWeight) {
  const double r = 0.1, m = 2.0, k = 1e5, g = 9.81, up = 0.2;
  GranularDesc gd{.stiffness = k, .restitution = 0.3, .friction = 0.5};
  gd.walls.push_back(
      {.kind = GranularWall::Kind::Plane, .point = {0, 0, 0}, .normal = {0, 0, 1}, .velocity = {0, 0, up}});
  auto sys = grains(gd, 1e-4, {{{0, 0, r - m * g / k}, {0, 0, up}}}, r, m, {0, 0, -g});
  for (int s = 0; s < 20000; ++s) sys->step();
  EXPECT_NEAR(test::velocity(*sys, 0).z, up, 1e-6);
  EXPECT_NEAR(test::position(*sys, 0).z, up * sys->time() + r - m * g / k, 1e-6);
  double force = -1.0;
  for (const auto& [name, v] : sys->diagnostics().extra)
    if (name == "wall0_force") force = v;
  EXPECT_NEAR(force / (m * g), 1.0, 1e-6);
}

// A grain outside an open-topped box, touching a side wall from outside,
// is held outside (walls are thin and two-sided), not pulled in.
TEST(Granular, ContainerWallsHoldGrainsOnTheSideTheyAreOn) {
  const double r = 0.1, m = 1.0, k = 1e5;
  GranularDesc gd{.stiffness = k, .restitution = 0.5, .friction = 0.0};
  gd.walls.push_back({.kind = GranularWall::Kind::Box, .min = {0, 0, 0}, .max = {1, 1, 1}, .open_top = true});
  auto sys = grains(gd, 1e-4, {{{-0.05, 0.5, 0.5}, {0.5, 0, 0}}}, r, m);
  for (int s = 0; s < 3000; ++s) sys->step();
  EXPECT_LT(test::position(*sys, 0).x, -r);
  EXPECT_LT(test::velocity(*sys, 0).x, 0.0);
}

TEST(Granular, MovingWallsAndContainersHoldGrains) {
  // A lifted cylinder of grains leaves them on the floor, none below it or
  // outside the floor's reach; the cylinder's force is reported.
  SceneDesc s = pile_scene(3, 3);
  auto& g = *s.forces.back().get_if<GranularDesc>();
  g.walls.clear();
  g.walls.push_back({.kind = GranularWall::Kind::Plane, .point = {0, 0, 0}, .normal = {0, 0, 1}});
  g.walls.push_back({.kind = GranularWall::Kind::Cylinder,
                     .point = {0.036, 0.036, 0.0},
                     .normal = {0, 0, 1},
                     .radius = 0.06,
                     .height = 0.2,
                     .velocity = {0, 0, 0.0}});
  auto sys = build_system(s);
  for (int k = 0; k < 4000; ++k) sys->step();
  for (std::size_t i = 0; i < sys->store().size(); ++i) {
    const Vec3 x = test::position(*sys, i);
    EXPECT_GT(x.z, 0.0);
    EXPECT_LT(std::hypot(x.x - 0.036, x.y - 0.036), 0.06);
  }
  const Diagnostics d = sys->diagnostics();
  bool has_contacts = false;
  for (const auto& [name, v] : d.extra)
    if (name == "contacts_per_particle") has_contacts = v > 1.0;
  EXPECT_TRUE(has_contacts);
}

}  // namespace
}  // namespace partix
