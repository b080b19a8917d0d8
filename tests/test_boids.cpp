#include <gtest/gtest.h>

#include <cmath>

#include "partix/spatial/neighbors.hpp"
#include "test_util.hpp"

namespace partix {
namespace {

#ifdef PARTIX_SANITIZED
constexpr int kScale = 4;  // sanitizer builds run shorter
#else
constexpr int kScale = 1;
#endif

SceneDesc flock(BoidsDesc b, std::int64_t n, double box, int dims = 3) {
  SceneDesc s;
  s.system.dt = 0.05;
  s.system.integrator = "semi-implicit-euler";
  b.dimensions = dims;
  b.box_min = {0, 0, 0};
  b.box_max = {box, box, dims == 2 ? 0.0 : box};
  s.forces.push_back(b);
  s.generators.push_back(UniformBoxDesc{
      .count = n, .min = b.box_min, .max = {box, box, dims == 2 ? 0.0 : box}, .speed = 1.0, .dimensions = dims});
  return s;
}

// Alignment alone at constant unit speed: the Vicsek-like setting of the
// ordering tests.
BoidsDesc alignment_only(double radius, double noise = 0.0, int topological = 0) {
  return BoidsDesc{.radius = radius,
                   .separation_radius = 0.0,
                   .separation = 0.0,
                   .alignment = 2.0,
                   .cohesion = 0.0,
                   .max_force = 10.0,
                   .min_speed = 1.0,
                   .max_speed = 1.0,
                   .topological = topological,
                   .noise = noise};
}

const Boids& boids_of(const System& sys) {
  for (const auto& k : sys.kernels())
    if (const auto* b = dynamic_cast<const Boids*>(k.get())) return *b;
  throw std::logic_error("no boids kernel");
}

FlockMeasures measures(const System& sys) {
  const Boids& k = boids_of(sys);
  return measure_flock(sys.store(), k.box(), k.desc().radius);
}

TEST(Boids, AlignmentAloneOrdersTheFlock) {
  const BoidsDesc b = alignment_only(2.0);
  auto sys = build_system(flock(b, 400, 8.0));
  EXPECT_LT(measures(*sys).polarisation, 0.2);
  for (int k = 0; k < 400; ++k) sys->step();  // full length: cheap even under sanitizers
  EXPECT_GT(measures(*sys).polarisation, 0.99);
}

TEST(Boids, SeparationAloneKeepsAgentsApart) {
  const double rs = 0.8;
  BoidsDesc b{.radius = rs,
              .separation_radius = rs,
              .separation = 4.0,
              .alignment = 0.0,
              .cohesion = 0.0,
              .max_force = 20.0,
              .min_speed = 0.0,
              .max_speed = 2.0};
  SceneDesc s = flock(b, 200, 10.0);
  s.forces.push_back(DragDesc{.linear = 2.0});  // damping: the agents come to rest
  auto sys = build_system(s);
  for (int k = 0; k < 1200 / kScale; ++k) sys->step();
  const ParticleStore& st = sys->store();
  const PeriodicBox box = boids_of(*sys).box();
  const PointsView p{st.vec(Attr::Position), st.stride(), st.size()};
  double closest = 1e300;
  for (std::size_t i = 0; i < st.size(); ++i)
    for (std::size_t j = i + 1; j < st.size(); ++j)
      closest = std::min(closest, std::sqrt(displacement(p, i, j, box).d2));
  EXPECT_GT(closest, 0.9 * rs);
}

TEST(Boids, CohesionAloneShrinksTheGroupMonotonically) {
  // Everyone sees everyone (open space, large radius); drag makes the pull
  // overdamped (gamma = 3 > 2 sqrt(cohesion)), so no overshoot.
  BoidsDesc b{.radius = 100.0,
              .separation_radius = 0.0,
              .separation = 0.0,
              .alignment = 0.0,
              .cohesion = 1.0,
              .max_force = 100.0,
              .min_speed = 0.0,
              .max_speed = 100.0,
              .boundary = FlockBoundary::Open};
  SceneDesc s = flock(b, 300, 10.0);
  s.forces.push_back(DragDesc{.linear = 3.0});
  auto sys = build_system(s);
  for (int k = 0; k < 5; ++k) sys->step();
  double last = measures(*sys).gyration_radius;
  const double start = last;
  for (int k = 0; k < 100; ++k) {
    sys->step();
    const double rg = measures(*sys).gyration_radius;
    ASSERT_LT(rg, last) << "step " << k;
    last = rg;
  }
  EXPECT_LT(last, 0.5 * start);
}

double mean_polarisation(double noise, std::int64_t n, int steps) {
  const BoidsDesc b = alignment_only(2.0, noise);
  auto sys = build_system(flock(b, n, 8.0));
  double sum = 0;
  int count = 0;
  for (int k = 0; k < steps; ++k) {
    sys->step();
    if (k >= steps / 2) sum += measures(*sys).polarisation, ++count;
  }
  return sum / count;
}

TEST(Boids, NoiseDisordersAndMaximumNoiseGivesOneOverSqrtN) {
  const std::int64_t n = 400;
  const int steps = 300 / kScale;
  // Polarisation falls with noise through the ordered phase (the
  // transition of this flock lies between 0.1 and 0.2: 1.00, 0.84, 0.11 at
  // full length) ...
  double last = 2.0;
  for (double eta : {0.0, 0.1, 0.2}) {
    const double p = mean_polarisation(eta, n, steps);
    EXPECT_LT(p, last) << "noise " << eta;
    last = p;
  }
  // ... and past it headings are random: about 1/sqrt(N) whatever the
  // noise (the time average still fluctuates, so no order among these).
  const double random = 1.0 / std::sqrt(static_cast<double>(n));
  for (double eta : {0.4, 1.0}) {
    const double p = mean_polarisation(eta, n, steps);
    EXPECT_GT(p, 0.5 * random) << "noise " << eta;
    EXPECT_LT(p, 2.0 * random) << "noise " << eta;
  }
}

// Builds a system of explicit agents and evaluates the boids accelerations.
std::vector<double> accelerations(SceneDesc s) {
  auto sys = build_system(s);
  sys->prepare_neighbors();
  sys->ensure_accelerations();
  const ParticleStore& st = sys->store();
  return {st.vec(Attr::Acceleration), st.vec(Attr::Acceleration) + st.vec_len()};
}

TEST(Boids, FieldOfViewIgnoresANeighbourStraightBehind) {
  SceneDesc s;
  s.forces.push_back(BoidsDesc{.radius = 1.0,
                               .separation_radius = 0.0,
                               .separation = 0.0,
                               .alignment = 1.0,
                               .cohesion = 1.0,
                               .fov_cos = std::cos(2.0),
                               .boundary = FlockBoundary::Open});
  s.bodies.push_back({.position = {0, 0, 0}, .velocity = {1, 0, 0}});
  s.bodies.push_back({.position = {-0.5, 0, 0}, .velocity = {0, 1, 0}});
  const auto a = accelerations(s);
  const std::size_t st = a.size() / 3;
  EXPECT_EQ(a[0], 0.0);  // agent 0 cannot see agent 1 behind it
  EXPECT_EQ(a[st], 0.0);
  EXPECT_NE(a[1], 0.0);  // agent 1 sees agent 0 ahead and steers
}

TEST(Boids, PeriodicNeighboursAcrossAFaceUseTheMinimumImage) {
  SceneDesc s;
  BoidsDesc b{.radius = 1.0,
              .separation_radius = 0.0,
              .separation = 0.0,
              .alignment = 0.0,
              .cohesion = 1.0,
              .box_min = {0, 0, 0},
              .box_max = {10, 10, 10}};
  s.forces.push_back(b);
  s.bodies.push_back({.position = {0.1, 5, 5}, .velocity = {0, 1, 0}});
  s.bodies.push_back({.position = {9.9, 5, 5}, .velocity = {0, 1, 0}});
  const auto a = accelerations(s);
  // Cohesion pulls each toward the other through the face: d = -0.2 for the
  // first (not 9.8), +0.2 for the second.
  EXPECT_NEAR(a[0], -0.2, 1e-12);
  EXPECT_NEAR(a[1], 0.2, 1e-12);
}

TEST(Boids, SpeedsStayInBoundsAndCoincidentAgentsGiveNoNaN) {
  BoidsDesc b{
      .radius = 1.0, .separation_radius = 0.5, .max_force = 50.0, .min_speed = 0.7, .max_speed = 1.3, .noise = 0.1};
  SceneDesc s = flock(b, 500, 6.0);
  for (int i = 0; i < 20; ++i) s.bodies.push_back({.position = {3, 3, 3}});  // coincident, at rest
  auto sys = build_system(s);
  for (int k = 0; k < 50; ++k) {
    sys->step();
    const ParticleStore& st = sys->store();
    for (std::size_t i = 0; i < st.size(); ++i) {
      double v2 = 0;
      for (int c = 0; c < 3; ++c) {
        ASSERT_TRUE(std::isfinite(st.component(Attr::Position, c)[i]));
        v2 += std::pow(st.component(Attr::Velocity, c)[i], 2);
      }
      ASSERT_GE(std::sqrt(v2), 0.7 - 1e-12);
      ASSERT_LE(std::sqrt(v2), 1.3 + 1e-12);
    }
  }
}

TEST(Boids, TwoDimensionalFlocksStayInThePlane) {
  BoidsDesc b{.radius = 1.5, .noise = 0.2};
  auto sys = build_system(flock(b, 300, 10.0, 2));
  for (int k = 0; k < 30; ++k) sys->step();
  for (std::size_t i = 0; i < sys->store().size(); ++i) {
    EXPECT_EQ(sys->store().component(Attr::Position, 2)[i], 0.0);
    EXPECT_EQ(sys->store().component(Attr::Velocity, 2)[i], 0.0);
  }
  EXPECT_FALSE(sys->store().has(Attr::Mass));
}

TEST(Boids, TopologicalNeighboursThroughTheKdTree) {
  // k = 1: agent 0 aligns with its nearest neighbour only, however far the
  // others are and however near the radius would put them.
  SceneDesc s;
  s.forces.push_back(BoidsDesc{.radius = 0.1,
                               .separation_radius = 0.0,
                               .separation = 0.0,
                               .alignment = 1.0,
                               .cohesion = 0.0,
                               .topological = 1,
                               .boundary = FlockBoundary::Open});
  s.bodies.push_back({.position = {0, 0, 0}, .velocity = {1, 0, 0}});
  s.bodies.push_back({.position = {3, 0, 0}, .velocity = {0, 2, 0}});  // nearest (far beyond the radius)
  s.bodies.push_back({.position = {0, 4, 0}, .velocity = {0, 0, 5}});  // second nearest: ignored
  const auto a = accelerations(s);
  const std::size_t st = a.size() / 3;
  EXPECT_DOUBLE_EQ(a[0], -1.0);
  EXPECT_DOUBLE_EQ(a[st], 2.0);
  EXPECT_DOUBLE_EQ(a[2 * st], 0.0);
  // And a topological flock orders over time.
  const BoidsDesc b = alignment_only(1.0, 0.0, 7);
  auto sys = build_system(flock(b, 300, 8.0));
  const double p0 = measures(*sys).polarisation;
  for (int k = 0; k < 400; ++k) sys->step();
  EXPECT_GT(measures(*sys).polarisation, p0 + 0.3);
  EXPECT_EQ(sys->neighbors()->method(), NeighborMethod::KdTree);
}

TEST(Boids, SameBitsWithOneAndTwoThreads) {
  auto run = [](int threads) {
    BoidsDesc b{.radius = 1.0, .fov_cos = 0.0, .noise = 0.3};
    SceneDesc s = flock(b, 20000 / kScale, 16.0);
    s.system.threads = threads;
    auto sys = build_system(s);
    for (int k = 0; k < 10; ++k) sys->step();
    return test::state_hash(sys->store());
  };
  const std::uint64_t one = run(1);
  EXPECT_EQ(run(2), one);
  EXPECT_EQ(run(3), one);
}

}  // namespace
}  // namespace partix
