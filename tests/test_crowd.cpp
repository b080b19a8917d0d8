// Crowds by the social force model against what is known of them: the
// driving term's relaxation, the pair and wall forces of Helbing, Farkas &
// Vicsek (2000), the floor field's geodesic distances, walls that hold under
// a crushing crowd, the flow through a bottleneck against its width
// (Seyfried et al. 2009), faster-is-slower, SVG plans and thread counts.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>

#include <unistd.h>

#include "partix/partix_scene.hpp"
#include "test_util.hpp"

namespace partix {
namespace {

using test::kReduced;

double extra(const Diagnostics& d, const std::string& name) {
  for (const auto& [k, v] : d.extra)
    if (k == name) return v;
  ADD_FAILURE() << "no diagnostic " << name;
  return NAN;
}

const SocialForce& social(const System& sys) {
  for (const auto& k : sys.kernels())
    if (const auto* s = dynamic_cast<const SocialForce*>(k.get())) return *s;
  throw std::logic_error("no social_force kernel");
}

// A room [0, L] x [0, L] with a door of width w centred on its right wall
// and an exit line 1 m past it.
SocialForceDesc room(double L, double w) {
  SocialForceDesc d;
  const double y0 = 0.5 * (L - w), y1 = 0.5 * (L + w);
  d.plan.add_polyline({L, y1, L, L, 0, L, 0, 0, L, 0, L, y0}, false);
  d.plan.exits.push_back({"door", {L + 1.0, y0 - 3.0, L + 1.0, y1 + 3.0}});
  return d;
}

SceneDesc evacuation(double L, double w, std::int64_t agents, double speed, double sd, std::uint64_t seed) {
  SceneDesc s;
  s.system.dt = 0.002;
  s.system.integrator = "semi-implicit-euler";
  s.system.seed = seed;
  s.generators.push_back(
      CrowdDesc{.region = {0.5, 0.5, L - 0.5, L - 0.5}, .count = agents, .speed = speed, .speed_sd = sd});
  s.forces.push_back(room(L, w));
  return s;
}

// Runs until `out` agents have left (or t_max); returns the exit times in order.
std::vector<double> exit_times(System& sys, std::size_t out, double t_max) {
  while (social(sys).exit_records().size() < out && sys.time() < t_max) sys.step();
  std::vector<double> t;
  for (const ExitRecord& r : social(sys).exit_records()) t.push_back(r.time);
  return t;
}

TEST(Crowds, FreeAgentRelaxesToItsDesiredSpeed) {
  // m dv/dt = m (v0 e - v) / tau: v = v0 (1 - exp(-t / tau)) from rest.
  SceneDesc s;
  s.system.dt = 1e-3;
  s.system.integrator = "semi-implicit-euler";
  s.radius = 0.3;
  s.bodies.push_back({.position = {0, 0, 0}, .mass = 80.0});
  SocialForceDesc d;
  d.direction = Vec3{3, 4, 0};
  d.desired_speed = 1.34;
  s.forces.push_back(d);
  auto sys = build_system(s);
  double worst = 0.0;
  for (int k = 1; k <= 2000; ++k) {
    sys->step();
    const Vec3 v = test::velocity(*sys, 0);
    const double expect = 1.34 * (1.0 - std::exp(-sys->time() / 0.5));
    worst = std::max(worst, std::abs(std::hypot(v.x, v.y) - expect));
    EXPECT_NEAR(v.x * 4.0 - v.y * 3.0, 0.0, 1e-12);  // along e = (3, 4) / 5
    EXPECT_EQ(v.z, 0.0);
  }
  std::printf("free agent: largest deviation from v0 (1 - exp(-t/tau)) %.2e m/s\n", worst);
  // Semi-implicit Euler's (1 - dt/tau)^n against exp(-t/tau): O(dt / tau).
  EXPECT_LT(worst, 2e-3 * 1.34);
}

TEST(Crowds, PairAndWallForcesAreThoseOfThePaper) {
  // Two agents overlapping by 0.05 m, sliding past each other, and a wall:
  // the accelerations against the formulas written out here.
  SceneDesc s;
  s.system.integrator = "semi-implicit-euler";
  s.bodies.push_back({.position = {0, 0, 0}, .velocity = {0, 1.0, 0}, .mass = 80.0, .radius = 0.3});
  s.bodies.push_back({.position = {0.55, 0, 0}, .velocity = {0, -0.5, 0}, .mass = 60.0, .radius = 0.3});
  s.bodies.push_back({.position = {5.0, 0.2, 0}, .velocity = {0.3, 0.4, 0}, .mass = 70.0, .radius = 0.25});
  SocialForceDesc d;
  d.direction = Vec3{1, 0, 0};
  d.desired_speed = 0.0;                             // no driving beyond -m v / tau
  d.plan.add_polyline({4.0, 0.0, 6.0, 0.0}, false);  // agent 2 is 0.2 m above it
  s.forces.push_back(d);
  auto sys = build_system(s);
  std::vector<double> a(3 * sys->store().stride(), 0.0);
  const ParticleStore& st = sys->store();
  const ForceState fs{st, st.vec(Attr::Position), st.vec(Attr::Velocity), 0.0, sys->neighbors()};
  social(*sys).accumulate(fs, a.data());
  const double A = 2000, B = 0.08, k = 1.2e5, kappa = 2.4e5, tau = 0.5;
  // Agent 0: n = (-1, 0) (from 1 toward 0), g = 0.6 - 0.55, t = (0, -1),
  // dv_t = (v1 - v0) . t = 1.5.
  const double g = 0.05, fn = A * std::exp(g / B) + k * g, ft = kappa * g * 1.5;
  const std::size_t S = st.stride();
  EXPECT_NEAR(a[0], -fn / 80.0, 1e-9);
  EXPECT_NEAR(a[S + 0], (-ft) / 80.0 - 1.0 / tau, 1e-9);
  EXPECT_NEAR(a[1], fn / 60.0, 1e-9);
  EXPECT_NEAR(a[S + 1], ft / 60.0 + 0.5 / tau, 1e-9);
  // Agent 2 against the wall y = 0: n = (0, 1), g = 0.25 - 0.2,
  // t = (-1, 0), v . t = -0.3; friction -kappa g (v . t) t.
  const double gw = 0.05, fw = A * std::exp(gw / B) + k * gw;
  EXPECT_NEAR(a[S + 2], fw / 70.0 - 0.4 / tau, 1e-9);
  EXPECT_NEAR(a[2], -kappa * gw * 0.3 / 70.0 - 0.3 / tau, 1e-9);
  EXPECT_EQ(a[2 * S + 0], 0.0);  // the plane's agents feel nothing along z
}

TEST(Crowds, FloorFieldIsTheGeodesicDistanceAroundWalls) {
  // A short exit at the origin; a wall from (2, -3) to (2, 3) between it
  // and the point (4, 0): the way round the wall's end is
  // |(4, 0) - (2, 3)| + |(2, 3) - (0, 0)|.
  Plan plan;
  plan.exits.push_back({"e", {0.0, -0.05, 0.0, 0.05}});
  FloorFieldDesc fd{.resolution = 0.05, .wall_distance = 0.0, .margin = 1.0};
  {
    const WallIndex none({}, 1.0);
    const FloorField f(none, plan.exits, {-5, -5, 5, 5}, fd);
    for (auto [x, y] : {std::pair{4.0, 0.0}, {3.0, 3.0}, {-2.0, 4.0}, {0.5, -4.5}}) {
      const double exact = std::hypot(x, y);
      EXPECT_NEAR(f.cost(x, y), exact, 0.03 * exact) << x << ", " << y;
      double ex = 0, ey = 0;
      f.direction(x, y, ex, ey);
      EXPECT_GT(-(ex * x + ey * y) / exact, 0.97) << "walks toward the exit from " << x << ", " << y;
    }
  }
  plan.add_polyline({2.0, -3.0, 2.0, 3.0}, false);
  const WallIndex walls(plan.walls, 1.0);
  const FloorField f(walls, plan.exits, {-5, -5, 5, 5}, fd);
  const double round = std::hypot(2.0, 3.0) * 2.0;
  EXPECT_NEAR(f.cost(4.0, 0.0), round, 0.03 * round);
  // Either side of the thin wall: 0.1 m apart, 3.6 m of walking apart.
  EXPECT_NEAR(f.cost(1.95, 0.0), 1.95, 0.05);
  const double beside = std::hypot(0.05, 3.0) + std::hypot(2.0, 3.0);
  EXPECT_NEAR(f.cost(2.05, 0.0), beside, 0.03 * beside);
  double ex = 0, ey = 0;
  f.direction(2.1, 0.0, ex, ey);
  EXPECT_LT(std::abs(ex), 0.3) << "beside the wall, the way is along it";
  // A closed box holds no way out.
  plan.add_polyline({3.0, -1.0, 4.5, -1.0, 4.5, 1.0, 3.0, 1.0}, true);
  const WallIndex boxed(plan.walls, 1.0);
  const FloorField g(boxed, plan.exits, {-5, -5, 5, 5}, fd);
  EXPECT_FALSE(std::isfinite(g.cost(4.0, 0.0)));
}

TEST(Crowds, NoAgentCrossesThinWallsUnderACrushingCrowd) {
  // 10,000 agents at 5 m/s pressing into the corner of two thin walls.
  const std::int64_t n = kReduced ? 1000 : 10000;
  const double side = std::sqrt(static_cast<double>(n) * std::numbers::pi * 0.09 / 0.4);
  SceneDesc s;
  // The step the crush needs: overlaps reach 0.1 m, where friction damps
  // relative sliding at kappa g (1/m_i + 1/m_j) = 600 /s, and the explicit
  // step is stable below 2 / 600 s.
  s.system.dt = 5e-4;
  s.system.integrator = "semi-implicit-euler";
  s.generators.push_back(CrowdDesc{.region = {0.0, 0.0, side, side}, .count = n, .speed = 5.0});
  SocialForceDesc d;
  d.direction = Vec3{-1, -1, 0};
  d.plan.add_polyline({side + 1.0, 0.0, 0.0, 0.0, 0.0, side + 1.0}, false);
  s.forces.push_back(d);
  auto sys = build_system(s);
  const int steps = kReduced ? 1000 : 6000;
  double deepest = INFINITY, fastest = 0.0;
  for (int k = 1; k <= steps; ++k) {
    sys->step();
    const ParticleStore& st = sys->store();
    const double* x = st.vec(Attr::Position);
    const double* v = st.vec(Attr::Velocity);
    for (std::size_t i = 0; i < st.size(); ++i) {
      deepest = std::min({deepest, x[i], x[st.stride() + i]});
      fastest = std::max(fastest, std::hypot(v[i], v[st.stride() + i]));
      ASSERT_TRUE(x[i] > 0.0 && x[st.stride() + i] > 0.0)
          << "agent " << st.ids()[i] << " crossed a wall at step " << k << ": " << format_vec3(test::position(*sys, i));
    }
  }
  const Diagnostics diag = sys->diagnostics();
  std::printf("crushing crowd: %lld agents, nearest centre %.3f m from a wall, %g guard pushes, fastest %.2f m/s\n",
              static_cast<long long>(n), deepest, extra(diag, "wall_guard_pushes"), fastest);
  EXPECT_GT(deepest, 0.0);
}

// scenes/bottleneck.toml's hall (12 m x 12 m) and corridor (4 m long) at width w.
SceneDesc bottleneck(double w, std::int64_t agents) {
  SceneDesc s;
  s.system.dt = 0.002;
  s.system.integrator = "semi-implicit-euler";
  s.generators.push_back(CrowdDesc{.region = {0.5, 0.5, 11.5, 11.5}, .count = agents, .speed_sd = 0.26});
  SocialForceDesc d;
  const double lo = 6.0 - 0.5 * w, hi = 6.0 + 0.5 * w;
  d.plan.add_polyline({12, hi, 12, 12, 0, 12, 0, 0, 12, 0, 12, lo}, false);
  d.plan.add_polyline({12, hi, 16, hi}, false);
  d.plan.add_polyline({12, lo, 16, lo}, false);
  d.plan.exits.push_back({"end", {17, 2, 17, 10}});
  s.forces.push_back(d);
  return s;
}

TEST(Crowds, WallGuardStopsAnAgentFlungThroughAThinWall) {
  // 300 m/s toward a thin wall 0.5 m away: one step of 2 ms would carry
  // it 0.6 m, through the wall, faster than any force could stop it. The
  // guard undoes the crossing path and keeps the centre off the wall.
  SceneDesc s;
  s.system.dt = 0.002;
  s.system.integrator = "semi-implicit-euler";
  s.bodies.push_back({.position = {0.3, 0.5, 0}, .velocity = {0.0, -300.0, 0}, .mass = 80.0, .radius = 0.3});
  s.bodies.push_back({.position = {2.0, 0.01, 0}, .velocity = {0.0, -300.0, 0}, .mass = 80.0, .radius = 0.3});
  SocialForceDesc d;
  d.direction = Vec3{0, -1, 0};
  d.plan.add_polyline({-1.0, 0.0, 3.0, 0.0}, false);
  s.forces.push_back(d);
  // The second starts inside the guard's band (0.01 m off the wall): the
  // build refuses agents placed in walls.
  EXPECT_THROW(build_system(s), SceneError);
  s.bodies.pop_back();
  auto sys = build_system(s);
  for (int k = 0; k < 200; ++k) {
    sys->step();
    ASSERT_GE(test::position(*sys, 0).y, 0.5 * 0.3 - 1e-12) << "step " << k;
  }
  EXPECT_GT(extra(sys->diagnostics(), "wall_guard_pushes"), 0.0);
}

TEST(Crowds, BottleneckFlowGrowsLinearlyWithWidth) {
  // Seyfried et al. (2009): the specific flow through a bottleneck is about
  // 1.9 persons per metre per second, the flow linear in the width. Flow
  // from the 20th to the 80th percentile of exit times, while the crowd
  // in front of the corridor is dense.
  // 150 agents in every build (with 60 the crowd at the door thins and the
  // 0.8 m flow falls to 0.93 /(m s)); sanitizer builds run three widths.
  const std::int64_t agents = 150;
  const std::vector<double> widths =
      kReduced ? std::vector<double>{0.8, 1.6, 2.4} : std::vector<double>{0.8, 1.2, 1.6, 2.0, 2.4};
  std::vector<double> flows;
  for (double w : widths) {
    auto sys = build_system(bottleneck(w, agents));
    const std::size_t want = static_cast<std::size_t>(4 * agents / 5) + 1;
    const std::vector<double> t = exit_times(*sys, want, 300.0);
    ASSERT_GE(t.size(), want) << "width " << w;
    const std::size_t a = static_cast<std::size_t>(agents / 5), b = want - 1;
    const double flow = static_cast<double>(b - a) / (t[b] - t[a]);
    flows.push_back(flow);
    std::printf("bottleneck %.1f m: flow %.2f /s, specific flow %.2f /(m s)\n", w, flow, flow / w);
    EXPECT_GE(flow / w, 1.0) << "width " << w;
    EXPECT_LE(flow / w, 2.5) << "width " << w;
  }
  // Least squares line through the points: R^2.
  const double n = static_cast<double>(widths.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
  for (std::size_t k = 0; k < widths.size(); ++k) {
    sx += widths[k];
    sy += flows[k];
    sxx += widths[k] * widths[k];
    sxy += widths[k] * flows[k];
    syy += flows[k] * flows[k];
  }
  const double cov = sxy - sx * sy / n, vx = sxx - sx * sx / n, vy = syy - sy * sy / n;
  const double r2 = cov * cov / (vx * vy), slope = cov / vx;
  std::printf("bottleneck: flow = %.2f w %+.2f, R^2 = %.3f\n", slope, (sy - slope * sx) / n, r2);
  EXPECT_GT(slope, 0.0);
  EXPECT_GT(r2, 0.9);
}

TEST(Crowds, DoorsCountEveryoneWhoPasses) {
  // A door across the corridor's mouth (x = 12, drawn upward, so the hall
  // is on its left): everyone who has left, and everyone in the corridor
  // now, crossed it once to the right, net of any who stepped back.
  SceneDesc s = bottleneck(1.2, kReduced ? 40 : 100);
  s.forces[0].get_if<SocialForceDesc>()->plan.doors.push_back({"mouth", {12.0, 5.0, 12.0, 7.0}});
  auto sys = build_system(s);
  for (int k = 0; k < (kReduced ? 10000 : 20000); ++k) sys->step();
  const SocialForce& sf = social(*sys);
  int net_right = 0, beyond = 0;
  for (const DoorRecord& r : sf.door_records()) net_right -= r.way;
  const ParticleStore& st = sys->store();
  for (std::size_t i = 0; i < st.size(); ++i) beyond += st.vec(Attr::Position)[i] > 12.0 ? 1 : 0;
  const int out = static_cast<int>(sf.exit_records().size());
  std::printf("door: %zu crossings, net %d to the right; %d out, %d in the corridor\n", sf.door_records().size(),
              net_right, out, beyond);
  EXPECT_GT(out, 10);
  EXPECT_EQ(net_right, out + beyond);
  EXPECT_EQ(extra(sys->diagnostics(), "door_mouth"), static_cast<double>(sf.door_records().size()));
}

TEST(Crowds, AgentsEmittedAtAnEntranceWalkToTheExit) {
  // An emitter at a corridor's entrance (a flat box at z = 0, 1 agent per
  // second for 30 s, walking in at 1 m/s) and an exit 20 m down: every
  // agent emitted is either still walking or out, and the first are out
  // after about 20 m / 1.34 m/s.
  SceneDesc s;
  s.system.dt = 0.005;
  s.system.integrator = "semi-implicit-euler";
  s.radius = 0.0;
  s.emitters.push_back(EmitterDesc{.rate = 1.0,
                                   .stop = 30.0,
                                   .shape = BoxShape{.min = {0.5, 0.5, 0.0}, .max = {1.5, 3.5, 0.0}},
                                   .direction = {1, 0, 0},
                                   .mass = 80.0,
                                   .radius_particle = 0.25});
  SocialForceDesc d;
  d.plan.add_polyline({0, 0, 22, 0}, false);
  d.plan.add_polyline({0, 4, 22, 4}, false);
  d.plan.add_polyline({0, 0, 0, 4}, false);
  d.plan.exits.push_back({"end", {21, 0, 21, 4}});
  s.forces.push_back(d);
  auto sys = build_system(s);
  while (sys->time() < 60.0) sys->step();
  const SocialForce& sf = social(*sys);
  ASSERT_FALSE(sf.exit_records().empty());
  std::printf("entrance: %llu emitted, %zu out (the first after %.1f s), %zu walking\n",
              static_cast<unsigned long long>(sys->emitted()), sf.exit_records().size(), sf.exit_records()[0].time,
              sys->store().size());
  EXPECT_EQ(sys->emitted(), sf.exit_records().size() + sys->store().size());
  EXPECT_NEAR(static_cast<double>(sys->emitted()), 30.0, 1.0);  // rate x time, within the carried fraction
  EXPECT_EQ(sys->store().size(), 0u) << "all out 30 s after the last came in";
  EXPECT_NEAR(sf.exit_records()[0].time, 20.0 / 1.34, 3.0);
}

TEST(Crowds, FasterIsSlower) {
  // Helbing, Farkas & Vicsek (2000), Fig. 1: 200 people leave a 15 m room
  // through a 1 m door; at 5 m/s arches clog the door and half the room
  // takes longer to leave than at 1.5 m/s. Two seeds each.
  const std::int64_t agents = kReduced ? 100 : 200;
  const std::size_t half = static_cast<std::size_t>(agents / 2);
  double calm = 0.0, panic = 0.0;
  for (std::uint64_t seed : kReduced ? std::vector<std::uint64_t>{1} : std::vector<std::uint64_t>{1, 2}) {
    for (double v0 : {1.5, 5.0}) {
      auto sys = build_system(evacuation(15.0, 1.0, agents, v0, 0.0, seed));
      const std::vector<double> t = exit_times(*sys, half, 300.0);
      const double th = t.size() >= half ? t[half - 1] : 300.0;
      std::printf("faster is slower: seed %llu, v0 %.1f m/s: half out after %.1f s\n",
                  static_cast<unsigned long long>(seed), v0, th);
      (v0 < 2.0 ? calm : panic) += th;
    }
  }
  EXPECT_GT(panic, 1.2 * calm);
}

TEST(Crowds, SameBitsWithOneTwoAndThreeThreads) {
  SceneDesc s = load_scene(std::string(PARTIX_SCENES) + "/evacuation.toml");
  std::uint64_t first = 0;
  std::size_t out = 0;
  for (int threads : {1, 2, 3}) {
    s.system.threads = threads;
    auto sys = build_system(s);
    for (int k = 0; k < (kReduced ? 500 : 3000); ++k) sys->step();
    const std::uint64_t h = test::state_hash(sys->store());
    if (threads == 1) {
      first = h;
      out = social(*sys).exit_records().size();
    }
    EXPECT_EQ(h, first) << threads << " threads";
    EXPECT_EQ(social(*sys).exit_records().size(), out);
  }
}

TEST(Crowds, OpposingStreamsFormLanes) {
  // scenes/corridor.toml: 40 + 40 agents walking east and west in a
  // periodic corridor 40 m x 4 m sort themselves into lanes (Helbing &
  // Molnar 1995): the lane order parameter (README) rises from the random
  // mix's value.
  SceneDesc s = load_scene(std::string(PARTIX_SCENES) + "/corridor.toml");
  auto sys = build_system(s);
  const double t_end = 120.0;  // in every build: lanes take two minutes to settle
  double early = 0.0, late = 0.0, speed = 0.0;
  int n_early = 0, n_late = 0;
  for (int k = 0; sys->time() < t_end - 1e-9; ++k) {
    sys->step();
    if (k % 100 != 0) continue;
    const Diagnostics d = sys->diagnostics();
    if (sys->time() < 5.0) early += extra(d, "lane_order"), ++n_early;
    if (sys->time() > t_end - 30.0) late += extra(d, "lane_order"), speed += extra(d, "mean_speed"), ++n_late;
  }
  early /= n_early;
  late /= n_late;
  speed /= n_late;
  std::printf("lanes: order %.2f in the first 5 s, %.2f in the last 30 s (mean speed %.2f m/s)\n", early, late, speed);
  EXPECT_GT(late, early + 0.2);
  EXPECT_GT(late, 0.6);
  EXPECT_GT(speed, 0.7) << "the streams flow, they do not jam";
}

// A periodic corridor 30 m x 4 m at density rho, everyone walking east
// (v0 = 1.34 +- 0.26 m/s, radii 0.2-0.25 m): the mean velocity along the
// corridor over 20-40 s, and the agents' mean desired speed.
std::pair<double, double> corridor_speed(double rho, double anisotropy) {
  SceneDesc s;
  s.system.dt = 0.005;
  s.system.integrator = "semi-implicit-euler";
  const double L = kReduced ? 15.0 : 30.0;
  s.generators.push_back(CrowdDesc{.region = {0.25, 0.25, L - 0.25, 3.75},
                                   .count = std::lround(rho * (L - 0.5) * 3.5),
                                   .radius_min = 0.2,
                                   .radius_max = 0.25,
                                   .speed_sd = 0.26,
                                   .direction = Vec3{1, 0, 0}});
  SocialForceDesc d;
  d.direction = Vec3{1, 0, 0};
  d.anisotropy = anisotropy;
  d.periodic.lo = {0, -1, -1};
  d.periodic.hi = {L, 5, 1};
  d.periodic.wrap = {true, false, false};
  d.plan.add_polyline({-5, 0, L + 5, 0}, false);
  d.plan.add_polyline({-5, 4, L + 5, 4}, false);
  s.forces.push_back(d);
  auto sys = build_system(s);
  const ParticleStore& st = sys->store();
  const std::size_t n = st.size();
  double v0 = 0.0;
  for (std::size_t i = 0; i < n; ++i) v0 += st.scalar(desired_speed_attribute())[i] / static_cast<double>(n);
  double vx = 0.0;
  int rows = 0;
  const int steps = kReduced ? 4000 : 8000;
  for (int k = 1; k <= steps; ++k) {
    sys->step();
    if (k > steps / 2 && k % 100 == 0) {
      for (std::size_t i = 0; i < n; ++i) vx += st.vec(Attr::Velocity)[i] / static_cast<double>(n);
      ++rows;
    }
  }
  return {vx / rows, v0};
}

TEST(Crowds, IsotropicForcesConserveTheMeanSpeedOfAPeriodicStream) {
  // Pair forces (exponential, body, friction) are equal and opposite and
  // the walls push across the corridor: the sum of m (v0 e - v) / tau over
  // the agents relaxes to zero, so the mean speed is the mean desired speed
  // at any density (not a fundamental diagram: anisotropy makes one).
  for (double rho : {0.5, 2.0}) {
    const auto [v, v0] = corridor_speed(rho, 1.0);
    std::printf("isotropic stream at %.1f /m^2: mean velocity %.4f m/s, mean desired speed %.4f m/s\n", rho, v, v0);
    EXPECT_NEAR(v, v0, 1e-3 * v0);
  }
}

TEST(Crowds, SpeedFallsWithDensityAsInTheFundamentalDiagram) {
  // With anisotropy lambda = 0.1 (Johansson, Helbing & Shukla 2007 fit
  // about that) those ahead push harder than those behind, and the steady
  // speed falls with density; against Weidmann's (1993)
  // v = 1.34 [1 - exp(-1.913 (1/rho - 1/5.4))].
  double previous = INFINITY;
  for (double rho : {0.5, 1.0, 1.5, 2.0, 2.5}) {
    const double v = corridor_speed(rho, 0.1).first;
    const double weidmann = 1.34 * (1.0 - std::exp(-1.913 * (1.0 / rho - 1.0 / 5.4)));
    std::printf("fundamental diagram: %.1f /m^2: %.2f m/s (Weidmann %.2f m/s)\n", rho, v, weidmann);
    EXPECT_LT(v, previous) << rho << " per m^2";
    previous = v;
  }
}

class SvgPlan : public ::testing::Test {
 protected:
  std::filesystem::path dir = make_dir();
  static std::filesystem::path make_dir() {
    auto d = std::filesystem::temp_directory_path() / ("partix_svg_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }
  void TearDown() override { std::filesystem::remove_all(dir); }
  std::string write(const std::string& body) {
    const std::filesystem::path p = dir / "plan.svg";
    std::ofstream(p) << "<?xml version=\"1.0\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 100 50\">\n"
                     << body << "</svg>\n";
    return p.string();
  }
  std::string error(const std::string& body) {
    try {
      load_svg_plan(write(body), 0.1);
    } catch (const std::exception& e) {
      return e.what();
    }
    return "";
  }
};

TEST_F(SvgPlan, ReadsWallsExitsAndTransforms) {
  const Plan p = load_svg_plan(write("<line x1=\"0\" y1=\"50\" x2=\"100\" y2=\"50\"/>\n"
                                     "<rect x=\"10\" y=\"10\" width=\"20\" height=\"10\"/>\n"
                                     "<g transform=\"translate(50, 0)\"><polyline points=\"0,0 10,0 10,10\"/></g>\n"
                                     "<path d=\"M 0 0 h 10 v 10 Z\"/>\n"
                                     "<line id=\"exit-east\" x1=\"100\" y1=\"0\" x2=\"100\" y2=\"20\"/>\n"
                                     "<line id=\"door-a\" x1=\"90\" y1=\"0\" x2=\"90\" y2=\"20\"/>\n"
                                     "<text id=\"ignore-label\">room</text>\n"
                                     "<g id=\"ignore-furniture\"><circle cx=\"5\" cy=\"5\" r=\"1\"/></g>\n"),
                               0.1);
  // 1 line + 4 rect edges + 2 polyline segments + 3 path segments (closed).
  ASSERT_EQ(p.walls.size(), 10u);
  ASSERT_EQ(p.doors.size(), 1u);
  EXPECT_EQ(p.doors[0].name, "door-a");
  ASSERT_EQ(p.exits.size(), 1u);
  EXPECT_EQ(p.exits[0].name, "exit-east");
  // y turned up over the viewBox's 50 units, 0.1 m per unit.
  auto near = [](const Segment& s, double x0, double y0, double x1, double y1) {
    return std::abs(s.x0 - x0) + std::abs(s.y0 - y0) + std::abs(s.x1 - x1) + std::abs(s.y1 - y1) < 1e-12;
  };
  EXPECT_TRUE(near(p.walls[0], 0, 0, 10, 0));
  EXPECT_TRUE(near(p.walls[1], 1, 4, 3, 4));  // rect's top edge in the drawing, y = 10
  EXPECT_TRUE(near(p.walls[5], 5, 5, 6, 5));  // translated polyline
  EXPECT_TRUE(near(p.walls[9], 1, 4, 0, 5));  // the path's closing edge
  EXPECT_TRUE(near(p.exits[0].line, 10, 5, 10, 3));
}

TEST_F(SvgPlan, BadDrawingsNameFileLineAndElement) {
  EXPECT_NE(
      error("<path id=\"arc\" d=\"M 0 0 C 1 1 2 2 3 3\"/>\n").find("plan.svg:3: <path> id=\"arc\": path command 'C'"),
      std::string::npos)
      << error("<path id=\"arc\" d=\"M 0 0 C 1 1 2 2 3 3\"/>\n");
  EXPECT_NE(error("<line x1=\"0\" y1=\"0\" x2=\"1\" y2=\"1\">\n").find("plan.svg:"), std::string::npos);
  EXPECT_NE(error("<line x1=\"0\" y1=\"0\" x2=\"1\" y2=\"1\">\n").find("malformed SVG"), std::string::npos);
  EXPECT_NE(error("<polyline points=\"0,0 1\"/>\n").find("<polyline>: expected points"), std::string::npos);
  EXPECT_NE(error("<g transform=\"skewX(3)\"><line x2=\"1\"/></g>\n").find("unsupported transform 'skewX'"),
            std::string::npos);
  EXPECT_NE(error("<polyline id=\"exit-a\" points=\"0,0 1,0 1,1\"/>\n").find("an exit must be one straight segment"),
            std::string::npos);
  EXPECT_NE(error("<circle cx=\"1\" cy=\"1\" r=\"1\"/>\n").find("curved shapes are not walls"), std::string::npos);
  EXPECT_NE(error("<text>nothing</text>\n").find("no walls or exits"), std::string::npos);
}

TEST(Crowds, SceneFromSvgPlanEvacuates) {
  // scenes/building.toml reads scenes/plans/floor.svg: it loads, every
  // agent can reach an exit, and the first leave through both exits.
  SceneDesc s = load_scene(std::string(PARTIX_SCENES) + "/building.toml");
  for (GeneratorDesc& g : s.generators)
    if (CrowdDesc* c = g.get_if<CrowdDesc>()) c->count = std::max<std::int64_t>(1, c->count / (kReduced ? 40 : 10));
  auto sys = build_system(s);
  const SocialForce& sf = social(*sys);
  EXPECT_GE(sf.desc().plan.exits.size(), 2u);
  EXPECT_GT(sf.desc().plan.walls.size(), 20u);
  while (sys->time() < 40.0 && sys->store().size() > 0) sys->step();
  std::vector<int> per_exit(sf.desc().plan.exits.size(), 0);
  for (const ExitRecord& r : sf.exit_records()) ++per_exit[static_cast<std::size_t>(r.exit)];
  for (std::size_t k = 0; k < per_exit.size(); ++k) EXPECT_GT(per_exit[k], 0) << sf.desc().plan.exits[k].name;
  // Everyone out passed a room's door (drawn as id="door-...").
  ASSERT_EQ(sf.desc().plan.doors.size(), 24u);
  EXPECT_GE(sf.door_records().size(), sf.exit_records().size());
}

}  // namespace
}  // namespace partix
