// The boids kernel's zone rules (Couzin et al. 2002): each rule against its
// definition on two or three agents, then the collective states the paper
// reports as the zone of orientation widens (swarm, torus, dynamic
// parallel, highly parallel), from scenes/mill.toml.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "test_util.hpp"

namespace partix {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

BoidsDesc zones(double orientation_radius = 2.0, double fov_deg = 135.0) {
  BoidsDesc b;
  b.rules = FlockRules::Zones;
  b.repulsion_radius = 1.0;
  b.orientation_radius = orientation_radius;
  b.radius = 14.0;
  b.fov_cos = fov_deg >= 180.0 ? -1.0 : std::cos(fov_deg * kDeg);
  b.turn_rate = 40.0 * kDeg;
  b.speed = 3.0;
  b.direction_noise = 0.0;
  b.boundary = FlockBoundary::Open;
  return b;
}

SceneDesc bodies(const BoidsDesc& b, std::initializer_list<std::pair<Vec3, Vec3>> agents) {
  SceneDesc s;
  s.system.dt = 0.1;
  s.system.integrator = "semi-implicit-euler";
  s.forces.push_back(b);
  for (const auto& [x, v] : agents) s.bodies.push_back({.position = x, .velocity = v});
  return s;
}

void expect_velocity(const System& sys, std::size_t i, Vec3 want) {
  const Vec3 v = test::velocity(sys, i);
  EXPECT_NEAR(v.x, want.x, 1e-12);
  EXPECT_NEAR(v.y, want.y, 1e-12);
  EXPECT_NEAR(v.z, want.z, 1e-12);
}

TEST(Couzin, AttractionTurnsAtMostTheTurningRate) {
  // Agent 1 is in agent 0's zone of attraction, square to its heading: the
  // desired direction is 90 degrees away, the turn 40 deg/s * 0.1 s.
  auto sys = build_system(bodies(zones(), {{{0, 0, 0}, {3, 0, 0}}, {{0, 5, 0}, {3, 0, 0}}}));
  sys->step();
  expect_velocity(*sys, 0, {3 * std::cos(4 * kDeg), 3 * std::sin(4 * kDeg), 0});
  expect_velocity(*sys, 1, {3 * std::cos(4 * kDeg), -3 * std::sin(4 * kDeg), 0});
  // Semi-implicit Euler at dt = tau: the paper's update, turn then move.
  const Vec3 x = test::position(*sys, 0);
  EXPECT_NEAR(x.x, 0.3 * std::cos(4 * kDeg), 1e-13);
  EXPECT_NEAR(x.y, 0.3 * std::sin(4 * kDeg), 1e-13);
}

TEST(Couzin, ASmallerTurnThanTheLimitIsTakenWhole) {
  // Agent 1 in agent 0's zone of orientation, 2 degrees off. The paper's
  // orientation sum counts the agent's own heading (eq. 2, j = 1..n_o), so
  // the desired direction is the bisector, 1 degree off, under the 4 degree
  // limit: agent 0 takes it exactly.
  const Vec3 h1{3 * std::cos(2 * kDeg), 3 * std::sin(2 * kDeg), 0};
  auto sys = build_system(bodies(zones(), {{{0, 0, 0}, {3, 0, 0}}, {{1.5, 0, 0}, h1}}));
  sys->step();
  expect_velocity(*sys, 0, {3 * std::cos(1 * kDeg), 3 * std::sin(1 * kDeg), 0});
}

TEST(Couzin, RepulsionOverridesOrientationAndAttraction) {
  // One neighbour too close above, one far below: only the close one counts,
  // and agent 0 turns away from it (down).
  auto sys = build_system(bodies(zones(), {{{0, 0, 0}, {3, 0, 0}}, {{0, 0.5, 0}, {3, 0, 0}}, {{0, -8, 0}, {3, 0, 0}}}));
  sys->step();
  expect_velocity(*sys, 0, {3 * std::cos(4 * kDeg), -3 * std::sin(4 * kDeg), 0});
}

TEST(Couzin, TheBlindAngleHidesANeighbourBehind) {
  // 270 degrees of perception: straight behind is blind, and the heading
  // stays. Seeing all around, the same neighbour pulls it round.
  auto blind = build_system(bodies(zones(2.0, 135.0), {{{0, 0, 0}, {3, 0, 0}}, {{-5, 0, 0}, {0, 3, 0}}}));
  blind->step();
  expect_velocity(*blind, 0, {3, 0, 0});
  auto all = build_system(bodies(zones(2.0, 180.0), {{{0, 0, 0}, {3, 0, 0}}, {{-5, 0, 0}, {0, 3, 0}}}));
  all->step();
  const Vec3 v = test::velocity(*all, 0);
  EXPECT_NEAR(std::acos(v.x / 3.0), 4 * kDeg, 1e-12);  // turned by the limit, toward the back
  EXPECT_NEAR(norm(v), 3.0, 1e-12);
}

TEST(Couzin, ConstantSpeedUnderNoise) {
  BoidsDesc b = zones();
  b.direction_noise = 0.05;
  SceneDesc s;
  s.system.dt = 0.1;
  s.system.integrator = "semi-implicit-euler";
  s.forces.push_back(b);
  s.generators.push_back(UniformBoxDesc{.count = 60, .min = {-4, -4, -4}, .max = {4, 4, 4}, .speed = 3.0});
  auto sys = build_system(s);
  for (int k = 0; k < 100; ++k) sys->step();
  for (std::size_t i = 0; i < sys->store().size(); ++i) EXPECT_NEAR(norm(test::velocity(*sys, i)), 3.0, 1e-12);
}

// The mean order parameters over the second half of the scene's run.
std::pair<double, double> steady_order(const std::vector<std::string>& sets) {
  const SceneDesc scene = load_scene(std::string(PARTIX_SCENES) + "/mill.toml", sets);
  auto sys = build_system(scene);
  double pol = 0, mill = 0;
  int samples = 0;
  for (std::int64_t k = 1; k <= scene.steps; ++k) {
    sys->step();
    if (k > scene.steps / 2 && k % 10 == 0) {
      for (const auto& [name, value] : sys->diagnostics().extra) {
        if (name == "polarisation") pol += value;
        if (name == "milling") mill += value;
      }
      ++samples;
    }
  }
  return {pol / samples, mill / samples};
}

TEST(Couzin, TheMillSceneSettlesIntoATorus) {
  // Couzin et al.'s torus: a narrow zone of orientation, a wide one of
  // attraction. Measured: milling 0.89, polarisation 0.10 (4 seeds).
  const auto [pol, mill] = steady_order({});
  EXPECT_GT(mill, 0.5);
  EXPECT_LT(pol, 0.2);
}

TEST(Couzin, WideningTheOrientationZoneGivesThePapersPhases) {
  // No zone of orientation: a swarm, neither polarised nor milling.
  const auto [swarm_p, swarm_m] = steady_order({"forces.0.orientation_radius=1.0", "forces.0.radius=13.0"});
  EXPECT_LT(swarm_p, 0.3);
  EXPECT_LT(swarm_m, 0.3);
  // Delta r_o = 4: dynamic parallel (polarised, with turns: ~0.90).
  const auto [dyn_p, dyn_m] = steady_order({"forces.0.orientation_radius=5.0", "forces.0.radius=17.0"});
  EXPECT_GT(dyn_p, 0.6);
  EXPECT_LT(dyn_p, 0.95);
  EXPECT_LT(dyn_m, 0.2);
  // Delta r_o = 13: highly parallel.
  const auto [par_p, par_m] = steady_order({"forces.0.orientation_radius=14.0", "forces.0.radius=26.0"});
  EXPECT_GT(par_p, 0.95);
  EXPECT_LT(par_m, 0.2);
}

TEST(Couzin, SameBitsWithOneAndTwoThreads) {
  SceneDesc s = load_scene(std::string(PARTIX_SCENES) + "/mill.toml");
  s.system.threads = 1;
  auto one = build_system(s);
  s.system.threads = 2;
  auto two = build_system(s);
  for (int k = 0; k < 300; ++k) {
    one->step();
    two->step();
  }
  EXPECT_EQ(test::state_hash(one->store()), test::state_hash(two->store()));
}

TEST(Couzin, SceneKeysAreChecked) {
  const std::string base = R"(
[simulation]
dt = 0.1
integrator = "semi-implicit-euler"
[[generators]]
type = "uniform_box"
count = 10
[[forces]]
type = "boids"
rules = "zones"
radius = 14.0
boundary = "open"
)";
  struct Case {
    std::string extra, message;
  } cases[] = {
      {"alignment = 2.0\n", "key 'forces[0].alignment': applies to rules = \"reynolds\""},
      {"orientation_radius = 20.0\n", "key 'forces[0].orientation_radius': expected a number in [1, 14]"},
      {"repulsion_radius = 0.0\n", "key 'forces[0].repulsion_radius'"},
      {"topological = 6\n", "rules = \"zones\" takes neighbours within radius only"},
      {"turn_rate = -1.0\n", "key 'forces[0].turn_rate': expected a number > 0"},
  };
  for (const Case& c : cases) {
    try {
      parse_scene(base + c.extra, "zones.toml");
      ADD_FAILURE() << "accepted: " << c.extra;
    } catch (const SceneError& e) {
      EXPECT_NE(std::string(e.what()).find(c.message), std::string::npos) << e.what();
    }
  }
  try {
    parse_scene(R"(
[simulation]
integrator = "leapfrog"
[[generators]]
type = "uniform_box"
[[forces]]
type = "boids"
rules = "zones"
)",
                "zones.toml");
    ADD_FAILURE() << "leapfrog accepted";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("expected \"semi-implicit-euler\""), std::string::npos) << e.what();
  }
  try {
    parse_scene("[[generators]]\ntype = \"uniform_box\"\n[[forces]]\ntype = \"boids\"\nspeed = 2.0\n", "r.toml");
    ADD_FAILURE() << "speed accepted under reynolds";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("applies to rules = \"zones\""), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace partix
