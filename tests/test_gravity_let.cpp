// Locally essential trees (forces/gravity_let.hpp), in one process: a
// Plummer sphere split in two as two ranks would hold it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "test_util.hpp"

namespace partix {
namespace {

using test::kReduced;

struct Part {
  ParticleStore store;
  Octree tree;
};

// The particles of `set` where take(i), with masses; the tree at theta.
void fill(Part& p, const ParticleSet& set, const std::vector<std::uint8_t>& take, bool want, double theta) {
  std::vector<double> x, y, z, m;
  for (std::size_t i = 0; i < set.size(); ++i)
    if ((take[i] != 0) == want)
      x.push_back(set.x[i]), y.push_back(set.y[i]), z.push_back(set.z[i]), m.push_back(set.m[i]);
  p.store.allocate(Attr::Mass);
  p.store.append({.x = x, .y = y, .z = z, .mass = m});
  const double* px = p.store.vec(Attr::Position);
  const std::size_t st = p.store.stride();
  p.tree.build(px, px + st, px + 2 * st, p.store.scalar(Attr::Mass), 1.0, p.store.size(),
               {.leaf_size = 16, .theta = theta});
}

std::vector<double> forces(const Part& p, const BarnesHutGravity& g, std::span<const LetTree> remote) {
  ForceState s{p.store, p.store.vec(Attr::Position), p.store.vec(Attr::Velocity), 0.0};
  s.octree = &p.tree;
  std::vector<double> a(p.store.vec_len(), 0.0);
  g.accumulate_with(s, a.data(), nullptr, remote, nullptr);
  return a;
}

struct Split {
  ParticleSet set;
  std::vector<std::uint8_t> in_a;
};

// Spatial: the two halves of x < 0.1 (a decomposition's domains);
// interleaved: every other particle (domains that overlap everywhere).
Split split(std::size_t n, bool spatial) {
  Split s;
  s.set = sample_plummer(PlummerDesc{.count = static_cast<std::int64_t>(n)}, 1.0, 7, 0);
  s.in_a.resize(n);
  for (std::size_t i = 0; i < n; ++i) s.in_a[i] = spatial ? s.set.x[i] < 0.1 : i % 2 == 0;
  return s;
}

// Pruning is exact: the group walks over the pruned tree meet what they
// meet in the whole tree (a LET cut for one box around everything keeps
// every node), so the forces have the same bits. The spatial split's LET
// is a fraction of the tree.
TEST(GravityLet, PrunedTreeGivesTheWholeTreesBits) {
  for (bool spatial : {true, false}) {
    const Split sp = split(kReduced ? 3000 : 8000, spatial);
    Part a, b;
    fill(a, sp.set, sp.in_a, true, 0.5);
    fill(b, sp.set, sp.in_a, false, 0.5);
    for (GravityPrecision prec : {GravityPrecision::Double, GravityPrecision::Mixed}) {
      const BarnesHutGravity g({.softening = 0.01, .theta = 0.5, .group_size = 64, .precision = prec});
      const std::vector<TargetBox> boxes = let_target_boxes(a.tree, 64, 128);
      ASSERT_FALSE(boxes.empty());
      const LetTree let = extract_let(b.tree, boxes);
      const TargetBox all{{-1e9, -1e9, -1e9}, {1e9, 1e9, 1e9}};
      const LetTree whole = extract_let(b.tree, std::span(&all, 1));
      EXPECT_EQ(whole.nodes.size(), b.tree.nodes().size());
      EXPECT_EQ(whole.points.size(), b.tree.size());
      const std::vector<double> f1 = forces(a, g, std::span(&let, 1)), f2 = forces(a, g, std::span(&whole, 1));
      ASSERT_EQ(f1, f2) << "spatial " << spatial;
    }
  }
}

// What one rank sends another grows with the surface between their
// domains, not with the particles: the fraction of the tree a spatial
// split's LET holds falls as N grows.
TEST(GravityLet, ImportedShareFallsWithN) {
  std::vector<double> share;
  for (std::size_t n : {4000, 32000, 128000}) {
    const Split sp = split(n, true);
    Part a, b;
    fill(a, sp.set, sp.in_a, true, 0.5);
    fill(b, sp.set, sp.in_a, false, 0.5);
    const LetTree let = extract_let(b.tree, let_target_boxes(a.tree, 64, 128));
    const TargetBox all{{-1e9, -1e9, -1e9}, {1e9, 1e9, 1e9}};
    const double whole = static_cast<double>(extract_let(b.tree, std::span(&all, 1)).bytes());
    share.push_back(static_cast<double>(let.bytes()) / whole);
    std::printf("N = %zu: LET %zu nodes + %zu points, %.0f%% of the other half's tree\n", n, let.nodes.size(),
                let.points.size(), 100.0 * share.back());
  }
  EXPECT_LT(share[1], share[0]);
  EXPECT_LT(share[2], 0.6 * share[0]);
}

// Own tree plus the other half's LET: the forces of the whole set on the
// half, to tree accuracy against direct summation, as accurate as one
// tree over everything (median and 99th percentile within 10%).
TEST(GravityLet, SplitForcesAreAsAccurateAsOneTree) {
  const Split sp = split(kReduced ? 3000 : 10000, true);
  Part a, b, all;
  fill(a, sp.set, sp.in_a, true, 0.5);
  fill(b, sp.set, sp.in_a, false, 0.5);
  const std::vector<std::uint8_t> everyone(sp.set.size(), 1);
  fill(all, sp.set, everyone, true, 0.5);
  const BarnesHutGravity g({.softening = 0.01, .theta = 0.5});
  const LetTree let = extract_let(b.tree, let_target_boxes(a.tree, 64, 128));
  const std::vector<double> split_a = forces(a, g, std::span(&let, 1));
  const std::vector<double> one = forces(all, g, {});
  std::vector<double> ref(all.store.vec_len(), 0.0);
  const DirectGravity direct({.solver = GravitySolver::Direct, .softening = 0.01});
  direct.accumulate(ForceState{all.store, all.store.vec(Attr::Position), all.store.vec(Attr::Velocity), 0.0},
                    ref.data());
  // a's particles are all's in the same order (the ones with in_a).
  std::vector<double> e_split, e_one;
  const std::size_t sa = a.store.stride(), so = all.store.stride();
  std::size_t k = 0;
  for (std::size_t i = 0; i < sp.set.size(); ++i) {
    if (!sp.in_a[i]) continue;
    double d1 = 0, d2 = 0, r2 = 0;
    for (int c = 0; c < 3; ++c) {
      const double r = ref[c * so + i];
      d1 += (split_a[c * sa + k] - r) * (split_a[c * sa + k] - r);
      d2 += (one[c * so + i] - r) * (one[c * so + i] - r);
      r2 += r * r;
    }
    e_split.push_back(std::sqrt(d1 / r2)), e_one.push_back(std::sqrt(d2 / r2));
    ++k;
  }
  ASSERT_EQ(k, a.store.size());
  std::sort(e_split.begin(), e_split.end()), std::sort(e_one.begin(), e_one.end());
  auto q = [](const std::vector<double>& v, double f) { return v[static_cast<std::size_t>(f * double(v.size() - 1))]; };
  std::printf("relative force error, split: median %.3g p99 %.3g; one tree: median %.3g p99 %.3g\n", q(e_split, 0.5),
              q(e_split, 0.99), q(e_one, 0.5), q(e_one, 0.99));
  EXPECT_LT(q(e_split, 0.5), 1.1 * q(e_one, 0.5));
  EXPECT_LT(q(e_split, 0.99), 1.1 * q(e_one, 0.99));
}

}  // namespace
}  // namespace partix
