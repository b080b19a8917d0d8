// Neighbour search inside the System: kernels declare their needs, the
// rebuild phase builds and reorders, and scene keys are validated.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "neighbor_points.hpp"
#include "partix/core/parallel.hpp"
#include "partix/partix_scene.hpp"
#include "partix/spatial/brute_force.hpp"
#include "partix/spatial/neighbors.hpp"
#include "test_util.hpp"

namespace partix {
namespace {

// Counts each particle's neighbours (by id) and adds a soft repulsion, so
// that results depend on which pairs were found and in which order.
class SoftRepulsion final : public ForceKernel {
 public:
  SoftRepulsion(double r, int k, PeriodicBox box) : r_(r), k_(k), box_(box) {}
  std::string_view name() const override { return "soft_repulsion"; }
  KernelNeeds needs() const override {
    return {.attributes = {}, .spatial = Spatial::None, .neighbors = {.radius = r_, .k = k_, .box = box_}};
  }
  void accumulate(const ForceState& s, double* a) const override {
    const PointsView p = s.points();
    const std::size_t st = s.stride();
    std::vector<std::uint32_t> count(s.n());
    parallel_for(s.n(), 256, [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i) {
        auto f = [&](std::uint32_t, double dx, double dy, double dz, double d2) {
          ++count[i];
          const double d = std::sqrt(d2);
          if (d == 0.0 || r_ == 0.0) return;
          const double w = (1.0 - d / r_) / d;
          a[i] -= w * dx;
          a[st + i] -= w * dy;
          a[2 * st + i] -= w * dz;
        };
        if (k_ > 0)
          s.neighbors->for_each_nearest(p, i, k_, f);
        else
          s.neighbors->for_each(p, i, r_, f);
      }
    });
    last_counts_.clear();
    for (std::size_t i = 0; i < s.n(); ++i) last_counts_[s.store.ids()[i]] = count[i];
  }
  void on_reindex(std::span<const std::uint32_t> old_index, std::size_t) override {
    ++reindexed_;
    reindex_size_ = old_index.size();
  }

  mutable std::map<std::uint64_t, std::uint32_t> last_counts_{};
  int reindexed_ = 0;
  std::size_t reindex_size_ = 0;

 private:
  double r_;
  int k_;
  PeriodicBox box_;
};

std::unique_ptr<System> make_system(const test::Points& pts, SystemDesc desc, SoftRepulsion** kernel, double r,
                                    int k = 0, PeriodicBox box = {}) {
  desc.integrator = "semi-implicit-euler";
  auto sys = std::make_unique<System>(desc);
  ParticleStore& st = sys->store();
  st.add(pts.n);
  for (std::size_t i = 0; i < pts.n; ++i)
    for (int c = 0; c < 3; ++c) st.component(Attr::Position, c)[i] = pts.x[c * pts.n + i];
  auto kr = std::make_unique<SoftRepulsion>(r, k, box);
  *kernel = kr.get();
  sys->add_kernel(std::move(kr));
  return sys;
}

TEST(NeighborsInSystem, ReorderKeepsIdsAndFindsTheSameNeighbours) {
  const test::Points pts = test::uniform_cube(3000, 21);
  const double r = test::radius_for_mean(3000, 20);
  SystemDesc desc;
  desc.dt = 1e-9;  // positions stay put to round-off: the pair sets are those of pts
  desc.neighbors.reorder_every = 1;
  SoftRepulsion* k = nullptr;
  auto sys = make_system(pts, desc, &k, r);
  sys->step();
  EXPECT_EQ(k->reindexed_, 1);
  EXPECT_EQ(k->reindex_size_, 3000u);
  // The store is now in cell order, not in id order.
  const std::uint64_t* ids = sys->store().ids();
  std::size_t moved = 0;
  for (std::size_t i = 0; i < 3000; ++i) moved += ids[i] != i;
  EXPECT_GT(moved, 2000u);
  ASSERT_NE(sys->neighbors(), nullptr);
  EXPECT_EQ(sys->neighbors()->method(), NeighborMethod::Grid);
  // Brute force over the original points, matched by id.
  const PointsView v = pts.view();
  for (std::uint64_t id = 0; id < 3000; ++id) {
    std::uint32_t c = 0;
    brute_force_radius(v, id, r, {}, [&](auto...) { ++c; });
    ASSERT_EQ(k->last_counts_.at(id), c) << "id " << id;
  }
}

TEST(NeighborsInSystem, CullingRebuildsBeforeKernelsRunAgain) {
  const test::Points pts = test::uniform_cube(3000, 24);
  const double r = test::radius_for_mean(3000, 20);
  SystemDesc desc;
  desc.dt = 1e-9;
  desc.cull.bounds_min = Vec3{0.0, 0.0, 0.0};
  desc.cull.bounds_max = Vec3{0.5, 1.0, 1.0};  // removes about half
  SoftRepulsion* k = nullptr;
  auto sys = make_system(pts, desc, &k, r);
  sys->step();
  ASSERT_LT(sys->store().size(), 2000u);
  // Evaluating the kernels now (as a snapshot does) must see the survivors only.
  sys->ensure_accelerations();
  EXPECT_EQ(k->last_counts_.size(), sys->store().size());
  const ParticleStore& st = sys->store();
  const PointsView v{st.vec(Attr::Position), st.stride(), st.size()};
  for (std::size_t i = 0; i < st.size(); ++i) {
    std::uint32_t c = 0;
    brute_force_radius(v, i, r, {}, [&](auto...) { ++c; });
    ASSERT_EQ(k->last_counts_.at(st.ids()[i]), c) << "id " << st.ids()[i];
  }
}

TEST(NeighborsInSystem, OnlyBuiltWhenAKernelNeedsIt) {
  auto sys = build_system(test::kepler_scene("leapfrog", 1e-3, 0.1));
  sys->step();
  EXPECT_EQ(sys->neighbors(), nullptr);
}

// State hash after 7 steps, and the fastest speed (the forces did act).
std::pair<std::uint64_t, double> run_hash(int threads, NeighborMethod m, int k, PeriodicBox box, bool verlet) {
  const test::Points pts = test::uniform_cube(20000, 22);
  SystemDesc desc;
  desc.dt = 1e-3;
  desc.threads = threads;
  desc.neighbors.method = m;
  desc.neighbors.reorder_every = 3;
  desc.neighbors.skin = verlet ? 0.005 : 0.0;
  desc.neighbors.verlet_list = verlet;
  SoftRepulsion* kr = nullptr;
  auto sys = make_system(pts, desc, &kr, test::radius_for_mean(20000, 15), k, box);
  for (int s = 0; s < 7; ++s) sys->step();
  double vmax = 0.0;
  for (std::size_t i = 0; i < sys->store().size(); ++i)
    vmax = std::max(vmax, std::abs(sys->store().component(Attr::Velocity, 0)[i]));
  return {test::state_hash(sys->store()), vmax};
}

TEST(NeighborsInSystem, SameBitsWithOneAndTwoThreads) {
  const PeriodicBox box{{0, 0, 0}, {1, 1, 1}, {true, true, true}};
  for (auto [m, k, periodic, verlet] :
       {std::tuple{NeighborMethod::Grid, 0, false, false}, std::tuple{NeighborMethod::Grid, 0, true, false},
        std::tuple{NeighborMethod::Grid, 0, false, true}, std::tuple{NeighborMethod::KdTree, 0, true, false},
        std::tuple{NeighborMethod::Auto, 7, true, false}}) {
    const PeriodicBox b = periodic ? box : PeriodicBox{};
    const auto one = run_hash(1, m, k, b, verlet);
    EXPECT_EQ(one.first, run_hash(2, m, k, b, verlet).first)
        << method_name(m) << " k " << k << " periodic " << periodic;
    EXPECT_GT(one.second, 1e-4);
  }
}

TEST(NeighborsInSystem, PeriodicPositionsAreWrappedIntoTheBox) {
  test::Points pts = test::uniform_cube(500, 23);
  pts.set(0, 1.25, -0.25, 3.0);
  const PeriodicBox box{{0, 0, 0}, {1, 1, 1}, {true, true, false}};
  SoftRepulsion* k = nullptr;
  SystemDesc desc;
  desc.dt = 1e-9;
  auto sys = make_system(pts, desc, &k, 0.1, 0, box);
  sys->step();
  const std::size_t i = sys->store().find(0);
  EXPECT_NEAR(sys->store().component(Attr::Position, 0)[i], 0.25, 1e-12);
  EXPECT_NEAR(sys->store().component(Attr::Position, 1)[i], 0.75, 1e-12);
  EXPECT_NEAR(sys->store().component(Attr::Position, 2)[i], 3.0, 1e-12);  // open axis untouched
}

std::string error_of(const std::string& text) {
  try {
    build_system(parse_scene(text, "bad.toml"));
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

#define EXPECT_HAS(msg, part) EXPECT_NE((msg).find(part), std::string::npos) << "message: " << (msg)

TEST(NeighborsInSystem, SceneKeysAreValidated) {
  EXPECT_HAS(error_of("[simulation]\nneighbors = \"octree\"\n"),
             "bad.toml:2:13: key 'simulation.neighbors': expected one of \"grid\", \"kdtree\", \"auto\"");
  EXPECT_HAS(error_of("[simulation]\nneighbors = 3\n"), "key 'simulation.neighbors'");
  EXPECT_HAS(error_of("[simulation]\nreorder_every = -1\n"), "bad.toml:2:17: key 'simulation.reorder_every'");
  EXPECT_HAS(error_of("[simulation]\nreorder_every = 2.5\n"), "expected an integer");
  EXPECT_HAS(error_of("[simulation]\nneighbor_skin = -0.1\n"),
             "key 'simulation.neighbor_skin': expected a number >= 0");
  EXPECT_HAS(error_of("[simulation]\nverlet_list = 1\n"), "key 'simulation.verlet_list': expected true or false");
  EXPECT_HAS(error_of("[simulation]\nverlet_list = true\n"),
             "key 'simulation.verlet_list': a Verlet list needs neighbor_skin > 0");
  EXPECT_HAS(error_of("[simulation]\nneighbour = \"grid\"\n"), "'simulation.neighbour': unknown key");
  const SceneDesc s =
      parse_scene("[simulation]\nneighbors = \"kdtree\"\nreorder_every = 0\nneighbor_skin = 0.1\n", "ok.toml");
  EXPECT_EQ(s.system.neighbors.method, NeighborMethod::KdTree);
  EXPECT_EQ(s.system.neighbors.reorder_every, 0);
  EXPECT_EQ(s.system.neighbors.skin, 0.1);
  EXPECT_EQ(parse_scene("", "ok.toml").system.neighbors.reorder_every, 100);
}

}  // namespace
}  // namespace partix
