// Every neighbour structure against brute force: the same neighbour sets,
// with bit-identical displacement vectors, for the point sets of issue 3.
#include <gtest/gtest.h>
#include <oneapi/tbb/task_arena.h>

#include <algorithm>
#include <tuple>
#include <vector>

#include "neighbor_points.hpp"
#include "partix/spatial/brute_force.hpp"
#include "partix/spatial/kdtree.hpp"
#include "partix/spatial/neighbors.hpp"
#include "partix/spatial/uniform_grid.hpp"
#include "partix/spatial/verlet_list.hpp"

namespace partix {
namespace {

using test::Points;
using Hit = std::tuple<std::uint32_t, double, double, double, double>;
using Hits = std::vector<std::vector<Hit>>;

template <class Query>
Hits collect(std::size_t n, Query&& q, bool sorted = true) {
  Hits out(n);
  for (std::size_t i = 0; i < n; ++i) {
    q(i, [&](std::uint32_t j, double dx, double dy, double dz, double d2) { out[i].emplace_back(j, dx, dy, dz, d2); });
    if (sorted) std::sort(out[i].begin(), out[i].end());
  }
  return out;
}

Hits brute(const Points& p, double r, const PeriodicBox& box) {
  const PointsView v = p.view();
  return collect(p.n, [&](std::size_t i, auto&& f) { brute_force_radius(v, i, r, box, f); });
}

std::size_t total(const Hits& h) {
  std::size_t t = 0;
  for (const auto& v : h) t += v.size();
  return t;
}

// Grid (dense and forced hashed), k-d tree, Verlet list and the facade all
// give brute force's answer. Returns the number of pairs, so each case can
// also check that it is not trivially empty.
std::size_t expect_all_match(const Points& p, double r, const PeriodicBox& box = {}) {
  const PointsView v = p.view();
  const Hits ref = brute(p, r, box);
  UniformGrid dense, hashed;
  dense.build(v, r, box);
  hashed.build(v, r, box, 1);
  if (dense.cell_count() > 1) {
    EXPECT_EQ(hashed.mode(), UniformGrid::Mode::Hashed);
  }
  EXPECT_EQ(ref, collect(p.n, [&](std::size_t i, auto&& f) { dense.for_each_neighbor(v, i, r, f); })) << "grid";
  EXPECT_EQ(ref, collect(p.n, [&](std::size_t i, auto&& f) { hashed.for_each_neighbor(v, i, r, f); })) << "hashed";
  KdTree tree;
  tree.build(v, box);
  EXPECT_EQ(ref, collect(p.n, [&](std::size_t i, auto&& f) { tree.for_each_neighbor(v, i, r, f); })) << "kdtree";
  // A smaller radius than the structures were built for: still exact.
  const double r_small = 0.5 * r;
  EXPECT_EQ(brute(p, r_small, box),
            collect(p.n, [&](std::size_t i, auto&& f) { dense.for_each_neighbor(v, i, r_small, f); }))
      << "grid, smaller r";
  const NeighborNeeds needs{.radius = r, .k = 0, .box = box};
  for (NeighborMethod m : {NeighborMethod::Grid, NeighborMethod::KdTree}) {
    Neighbors nb(NeighborDesc{.method = m, .reorder_every = 0, .skin = 0.0, .verlet_list = false}, needs, false);
    nb.update(v, false);
    EXPECT_EQ(ref, collect(p.n, [&](std::size_t i, auto&& f) { nb.for_each(v, i, r, f); })) << method_name(m);
  }
  Neighbors verlet(
      NeighborDesc{.method = NeighborMethod::Grid, .reorder_every = 0, .skin = 0.3 * r, .verlet_list = true}, needs,
      false);
  verlet.update(v, false);
  EXPECT_EQ(ref, collect(p.n, [&](std::size_t i, auto&& f) { verlet.for_each(v, i, r, f); })) << "verlet";
  return total(ref);
}

TEST(Neighbors, UniformRandom) {
  const Points p = test::uniform_cube(3000, 1);
  const std::size_t pairs = expect_all_match(p, test::radius_for_mean(3000, 30));
  // About 30 per particle, fewer at the faces.
  EXPECT_GT(pairs, 3000u * 20);
  EXPECT_LT(pairs, 3000u * 32);
}

TEST(Neighbors, PlummerClustered) {
  const Points p = test::plummer(3000, 2);
  EXPECT_GT(expect_all_match(p, 0.3), 3000u * 5);
}

TEST(Neighbors, AllCoincident) {
  Points p = test::make_points(40);
  for (std::size_t i = 0; i < p.n; ++i) p.set(i, 0.25, -3.0, 7.5);
  // Every other particle, at distance 0, and never itself.
  EXPECT_EQ(expect_all_match(p, 0.1), 40u * 39);
}

TEST(Neighbors, AllOnALine) {
  Points p = test::make_points(300);
  for (std::size_t i = 0; i < p.n; ++i) p.set(i, 0.37 * static_cast<double>(i), 0.0, 0.0);
  // Spacing 0.37: two on each side, fewer at the ends.
  EXPECT_EQ(expect_all_match(p, 1.0), 300u * 4 - 6);
  // Integer spacing and r = 1: each pair at exactly r is in (2 per interior point).
  for (std::size_t i = 0; i < p.n; ++i) p.set(i, static_cast<double>(i), 1.0, 2.0);
  EXPECT_EQ(expect_all_match(p, 1.0), 2u * (300 - 1));
}

TEST(Neighbors, TiesAtExactlyRAreIncluded) {
  // Integer lattice, r = 1: six neighbours in the interior, all at d2 = 1.
  Points p = test::make_points(125);
  for (std::size_t i = 0; i < 125; ++i)
    p.set(i, static_cast<double>(i % 5), static_cast<double>(i / 5 % 5), static_cast<double>(i / 25));
  // 3 axes x 5 x 5 lines x 4 bonds x 2 directions.
  EXPECT_EQ(expect_all_match(p, 1.0), 3u * 25 * 4 * 2);
  // Periodic 5^3 box: every point has exactly 6.
  const PeriodicBox box{{0, 0, 0}, {5, 5, 5}, {true, true, true}};
  EXPECT_EQ(expect_all_match(p, 1.0, box), 125u * 6);
}

TEST(Neighbors, TinySystems) {
  EXPECT_EQ(expect_all_match(test::make_points(0), 1.0), 0u);
  Points one = test::make_points(1);
  one.set(0, 1, 2, 3);
  EXPECT_EQ(expect_all_match(one, 1.0), 0u);
  Points two = test::make_points(2);
  two.set(0, 0, 0, 0);
  two.set(1, 0, 0.5, 0);
  EXPECT_EQ(expect_all_match(two, 0.5), 2u);  // exactly r apart
  EXPECT_EQ(expect_all_match(two, 0.49), 0u);
}

TEST(Neighbors, OnePointFarAway) {
  Points p = test::uniform_cube(2000, 3);
  p.set(1999, 1e9, 0.5, 0.5);
  const double r = test::radius_for_mean(2000, 20);
  EXPECT_GT(expect_all_match(p, r), 2000u * 10);
  // The bounding box would need ~1e13 cells: hashed cells, O(n) memory.
  UniformGrid g;
  g.build(p.view(), r);
  EXPECT_EQ(g.mode(), UniformGrid::Mode::Hashed);
  EXPECT_LT(g.bytes(), 2000u * 64);
}

TEST(Neighbors, CoordinatesNear1e12) {
  const Points p = test::uniform_cube(2000, 4, 1.0, 1e12);
  EXPECT_GT(expect_all_match(p, test::radius_for_mean(2000, 20)), 2000u * 10);
}

TEST(Neighbors, PeriodicBoxWithPointsOnFaces) {
  Points p = test::uniform_cube(2000, 5);
  // Points exactly on the low and high faces, edges and corners.
  for (std::size_t i = 0; i < 200; ++i) {
    const double a = i % 2 ? 0.0 : 1.0, b = (i / 2) % 2 ? 0.0 : 1.0;
    if (i < 100)
      p.set(i, a, p.x[p.n + i], p.x[2 * p.n + i]);
    else
      p.set(i, a, b, i % 7 ? p.x[2 * p.n + i] : a);
  }
  const PeriodicBox box{{0, 0, 0}, {1, 1, 1}, {true, true, true}};
  const double r = test::radius_for_mean(2000, 30);
  const std::size_t wrapped = expect_all_match(p, r, box);
  // Without wrapping the points at the faces would lose neighbours.
  EXPECT_GT(wrapped, total(brute(p, r, {})) + 2000);
  // A box shorter than 2r (one cell per axis; images overlap in the tree).
  EXPECT_GT(expect_all_match(test::uniform_cube(300, 6), 0.6, box), 300u * 100);
  // Two wrapped axes and an open one, everything in a plane (a 2D flock).
  Points flat = test::uniform_cube(2000, 7);
  for (std::size_t i = 0; i < flat.n; ++i) flat.x[2 * flat.n + i] = 0.0;
  const PeriodicBox box2{{0, 0, 0}, {1, 1, 0}, {true, true, false}};
  EXPECT_GT(expect_all_match(flat, 0.03, box2), 2000u * 3);
}

Hits brute_nearest(const Points& p, int k, const PeriodicBox& box) {
  const PointsView v = p.view();
  return collect(
      p.n, [&](std::size_t i, auto&& f) { brute_force_nearest(v, i, k, box, f); }, false);
}

void expect_nearest_match(const Points& p, int k, const PeriodicBox& box = {}) {
  const PointsView v = p.view();
  KdTree tree;
  tree.build(v, box);
  const Hits ref = brute_nearest(p, k, box);
  // Order matters here: (d2, j) ascending.
  EXPECT_EQ(ref, collect(
                     p.n, [&](std::size_t i, auto&& f) { tree.for_each_nearest(v, i, k, f); }, false))
      << "k " << k;
  for (const auto& h : ref) EXPECT_EQ(h.size(), std::min<std::size_t>(k, p.n ? p.n - 1 : 0));
}

TEST(Neighbors, NearestWithTies) {
  // Lattice: 6 at distance 1, 12 at sqrt 2: k = 3 and 8 cut through ties,
  // which the lower index wins.
  Points p = test::make_points(64);
  for (std::size_t i = 0; i < 64; ++i)
    p.set(i, static_cast<double>(i % 4), static_cast<double>(i / 4 % 4), static_cast<double>(i / 16));
  for (int k : {1, 3, 8, 20}) expect_nearest_match(p, k);
  expect_nearest_match(p, 3, PeriodicBox{{0, 0, 0}, {4, 4, 4}, {true, true, true}});
  Points same = test::make_points(30);
  for (std::size_t i = 0; i < same.n; ++i) same.set(i, 1, 1, 1);
  expect_nearest_match(same, 7);
  expect_nearest_match(test::uniform_cube(2000, 8), 7);
  expect_nearest_match(test::plummer(2000, 9), 7);
  expect_nearest_match(test::uniform_cube(1500, 10), 7, PeriodicBox{{0, 0, 0}, {1, 1, 1}, {true, true, true}});
  expect_nearest_match(test::uniform_cube(5, 11), 7);  // fewer than k others
  expect_nearest_match(test::make_points(0), 3);
}

// The visiting sequence (order included) and the cell order with 1 and 2
// threads, at a size where the sort's chunking differs between them.
TEST(Neighbors, SameResultsWithOneAndTwoThreads) {
  const Points p = test::uniform_cube(70000, 12);
  const PointsView v = p.view();
  const double r = test::radius_for_mean(70000, 10);
  auto run = [&](int threads, bool periodic) {
    oneapi::tbb::task_arena arena(threads);
    std::pair<std::vector<std::uint32_t>, Hits> out;
    arena.execute([&] {
      UniformGrid g;
      const PeriodicBox box{{0, 0, 0}, {1, 1, 1}, {periodic, periodic, periodic}};
      g.build(v, r, box);
      out.first.assign(g.order().begin(), g.order().end());
      out.second = collect(
          p.n, [&](std::size_t i, auto&& f) { g.for_each_neighbor(v, i, r, f); }, false);
    });
    return out;
  };
  for (bool periodic : {false, true}) {
    const auto one = run(1, periodic), two = run(2, periodic);
    EXPECT_EQ(one.first, two.first);
    EXPECT_EQ(one.second, two.second);
    EXPECT_GT(total(one.second), 70000u * 5);
  }
}

TEST(Neighbors, CellOrderIsAStableSortByCell) {
  const Points p = test::uniform_cube(5000, 13);
  UniformGrid g;
  g.build(p.view(), 0.1);
  ASSERT_EQ(g.mode(), UniformGrid::Mode::Dense);
  const auto d = g.dims();
  EXPECT_EQ(d[0], 10);
  double lo[3];
  for (int a = 0; a < 3; ++a) lo[a] = *std::min_element(p.x.begin() + a * p.n, p.x.begin() + (a + 1) * p.n);
  auto cell = [&](std::uint32_t i) {
    std::int64_t c[3];
    for (int a = 0; a < 3; ++a)
      c[a] = std::min<std::int64_t>(d[a] - 1, static_cast<std::int64_t>((p.x[a * p.n + i] - lo[a]) / g.cell_side(a)));
    return c[0] + d[0] * (c[1] + d[1] * c[2]);
  };
  const auto order = g.order();
  ASSERT_EQ(order.size(), p.n);
  std::vector<std::uint32_t> seen(order.begin(), order.end());
  std::sort(seen.begin(), seen.end());
  for (std::uint32_t i = 0; i < p.n; ++i) ASSERT_EQ(seen[i], i);
  for (std::size_t k = 1; k < order.size(); ++k) {
    const auto a = cell(order[k - 1]), b = cell(order[k]);
    ASSERT_TRUE(a < b || (a == b && order[k - 1] < order[k])) << k;
  }
}

TEST(Neighbors, ChoiceFollowsTheNeeds) {
  const NeighborDesc automatic{};
  EXPECT_EQ(Neighbors(automatic, {.radius = 0.1, .k = 0, .box = {}}, false).method(), NeighborMethod::Grid);
  EXPECT_EQ(Neighbors(automatic, {.radius = 0.0, .k = 7, .box = {}}, false).method(), NeighborMethod::KdTree);
  EXPECT_EQ(Neighbors(automatic, {.radius = 0.1, .k = 0, .box = {}}, true).method(), NeighborMethod::KdTree);
  NeighborDesc grid{};
  grid.method = NeighborMethod::Grid;
  EXPECT_THROW(Neighbors(grid, {.radius = 0.0, .k = 7, .box = {}}, false), std::invalid_argument);
  NeighborDesc verlet{};
  verlet.verlet_list = true;
  EXPECT_THROW(Neighbors(verlet, {.radius = 0.1, .k = 0, .box = {}}, false), std::invalid_argument);
  const Neighbors nb(automatic, {.radius = 0.1, .k = 0, .box = {}}, false);
  EXPECT_NE(nb.describe().find("auto: radius queries only"), std::string::npos) << nb.describe();
}

TEST(Neighbors, SkinPolicies) {
  Points p = test::uniform_cube(2000, 14);
  const double r = 0.08;
  const NeighborNeeds needs{.radius = r, .k = 0, .box = {}};
  Neighbors verlet({.method = NeighborMethod::Grid, .reorder_every = 0, .skin = 0.02, .verlet_list = true}, needs,
                   false);
  EXPECT_TRUE(verlet.update(p.view(), false));
  EXPECT_FALSE(verlet.update(p.view(), false));  // nobody moved
  // Move everyone by less than skin / 2: the list is kept and still exact.
  for (std::size_t i = 0; i < p.n; ++i) p.x[i] += 0.009 * std::sin(static_cast<double>(i));
  EXPECT_FALSE(verlet.update(p.view(), false));
  const PointsView v = p.view();
  EXPECT_EQ(brute(p, r, {}), collect(p.n, [&](std::size_t i, auto&& f) { verlet.for_each(v, i, r, f); }));
  // One particle beyond skin / 2: rebuilt.
  p.x[7] += 0.0111;
  EXPECT_TRUE(verlet.update(p.view(), false));
  EXPECT_EQ(verlet.builds(), 2);
  Neighbors tree({.method = NeighborMethod::KdTree, .reorder_every = 0, .skin = 0.02, .verlet_list = false}, needs,
                 false);
  EXPECT_TRUE(tree.update(v, false));
  for (std::size_t i = 0; i < p.n; ++i) p.x[p.n + i] -= 0.009 * std::cos(static_cast<double>(i));
  EXPECT_FALSE(tree.update(v, false));
  EXPECT_EQ(brute(p, r, {}), collect(p.n, [&](std::size_t i, auto&& f) { tree.for_each(v, i, r, f); }));
}

}  // namespace
}  // namespace partix
