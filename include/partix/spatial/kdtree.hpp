#pragma once
/// \file
/// k-d tree: nanoflann (1.4.x API) over the store's SoA position blocks
/// through a dataset adaptor, so the tree holds only its index permutation
/// and nodes, never a copy of the coordinates.
///
/// nanoflann's own result sets keep only points strictly closer than the
/// worst distance, and its metric is evaluated in its own order; partix's
/// result sets below take every candidate nanoflann proposes under a
/// slightly widened bound, then decide membership with the exact rule of
/// neighbor_types.hpp (d2 <= r2, ties by index), computed from the state
/// asked for. That keeps the tree's answers identical to the grid's and to
/// brute force, ties at exactly r included.
///
/// Periodic axes: positions must lie inside the box (System wraps them);
/// a query near a face also searches the images of the query point shifted
/// by one box length across that face.
#include <nanoflann.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <utility>
#include <vector>

#include "partix/spatial/neighbor_types.hpp"

namespace partix {

/// The dataset adaptor nanoflann reads points through: component c of point
/// i is at x[c*stride + i], straight out of the store.
struct SoaCloud {
  PointsView p{};
  std::size_t kdtree_get_point_count() const { return p.n; }
  double kdtree_get_pt(std::uint32_t i, std::size_t c) const { return p.x[c * p.stride + i]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;  // nanoflann computes it
  }
};

using KdMetric = nanoflann::L2_Simple_Adaptor<double, SoaCloud, double, std::uint32_t>;
using KdIndex = nanoflann::KDTreeSingleIndexAdaptor<KdMetric, SoaCloud, 3, std::uint32_t>;

namespace detail {

/// Widens a squared bound so that nanoflann's strict "dist < worst" and its
/// own rounding never drop a point the exact rule keeps.
inline double widen(double d2) { return std::nextafter(d2 * (1.0 + 1e-12), std::numeric_limits<double>::infinity()); }

}  // namespace detail

class KdTree {
 public:
  KdTree() = default;
  KdTree(const KdTree&) = delete;  // nanoflann holds a reference to cloud_
  KdTree& operator=(const KdTree&) = delete;

  /// Builds over p (serial: nanoflann 1.4 has no parallel build). slack
  /// widens every query's pruning bound, so queries stay exact for states
  /// in which no particle has moved more than slack since this build.
  void build(const PointsView& p, const PeriodicBox& box = {}, double slack = 0.0, std::size_t leaf_size = 10);

  template <class F>
  void for_each_neighbor(const PointsView& s, std::size_t i, double r, F&& f) const;
  template <class F>
  void for_each_nearest(const PointsView& s, std::size_t i, int k, F&& f) const;

  std::size_t size() const { return cloud_.p.n; }
  const PointsView& points() const { return cloud_.p; }
  /// Bytes of index, nodes and pool (not the coordinates: the store's).
  std::size_t bytes() const { return index_ ? index_->usedMemory(*index_) : 0; }

 private:
  /// Box-length shifts of the query point to search: 0 always, +-L across
  /// faces within reach of the query.
  int image_shifts(const double q[3], double reach, double out[27][3]) const;

  SoaCloud cloud_{};
  PeriodicBox box_{};
  double slack_ = 0.0;
  std::unique_ptr<KdIndex> index_{};
};

// ---- implementation of the templates ----

namespace detail {

/// Radius result set: forwards every exact hit to the visitor at once (open
/// space), or collects candidates for de-duplication (periodic images).
template <class F>
struct KdRadiusSet {
  const PointsView& s;
  std::size_t self;
  double r2;
  double worst;
  const PeriodicBox& box;
  F& f;
  std::vector<std::uint32_t>* collect;
  double worstDist() const { return worst; }
  bool full() const { return true; }
  bool addPoint(double, std::uint32_t j) {
    if (j == self) return true;
    if (collect) {
      collect->push_back(j);
      return true;
    }
    const Displacement d = displacement(s, self, j, box);
    if (d.d2 <= r2) f(j, d.dx, d.dy, d.dz, d.d2);
    return true;
  }
};

/// k-nearest result set ordered by (d2, j); one set spans all images, so a
/// point found twice is kept once.
struct KdNearestSet {
  const PointsView& s;
  std::size_t self;
  const PeriodicBox& box;
  double slack;  ///< room for states moved since the build
  std::vector<std::pair<double, std::uint32_t>>& best;
  std::size_t k;
  bool full() const { return best.size() == k; }
  double worstDist() const {
    if (best.size() < k) return std::numeric_limits<double>::infinity();
    const double w = std::sqrt(best.back().first) + slack;
    return widen(w * w);
  }
  bool addPoint(double, std::uint32_t j) {
    if (j == self) return true;
    const std::pair<double, std::uint32_t> e{displacement(s, self, j, box).d2, j};
    if (best.size() == k && !(e < best.back())) return true;
    for (const auto& b : best)
      if (b.second == j) return true;
    best.insert(std::upper_bound(best.begin(), best.end(), e), e);
    if (best.size() > k) best.pop_back();
    return true;
  }
};

}  // namespace detail

template <class F>
void KdTree::for_each_neighbor(const PointsView& s, std::size_t i, double r, F&& f) const {
  if (!index_ || cloud_.p.n == 0) return;
  const double q[3] = {s(i, 0), s(i, 1), s(i, 2)};
  const double reach = r + slack_;
  if (!box_.any()) {
    detail::KdRadiusSet<F> set{s, i, r * r, detail::widen(reach * reach), box_, f, nullptr};
    index_->findNeighbors(set, q, nanoflann::SearchParams(32, 0.0f, false));
    return;
  }
  thread_local std::vector<std::uint32_t> cand;
  cand.clear();
  double shifts[27][3];
  const int m = image_shifts(q, reach, shifts);
  for (int a = 0; a < m; ++a) {
    const double qs[3] = {q[0] + shifts[a][0], q[1] + shifts[a][1], q[2] + shifts[a][2]};
    detail::KdRadiusSet<F> set{s, i, r * r, detail::widen(reach * reach), box_, f, &cand};
    index_->findNeighbors(set, qs, nanoflann::SearchParams(32, 0.0f, false));
  }
  /// A box shorter than two radii lets one point answer from two images.
  std::sort(cand.begin(), cand.end());
  cand.erase(std::unique(cand.begin(), cand.end()), cand.end());
  for (std::uint32_t j : cand) {
    const Displacement d = displacement(s, i, j, box_);
    if (d.d2 <= r * r) f(j, d.dx, d.dy, d.dz, d.d2);
  }
}

template <class F>
void KdTree::for_each_nearest(const PointsView& s, std::size_t i, int k, F&& f) const {
  if (!index_ || cloud_.p.n == 0 || k <= 0) return;
  thread_local std::vector<std::pair<double, std::uint32_t>> best;
  best.clear();
  const double q[3] = {s(i, 0), s(i, 1), s(i, 2)};
  detail::KdNearestSet set{s, i, box_, slack_, best, static_cast<std::size_t>(k)};
  index_->findNeighbors(set, q, nanoflann::SearchParams(32, 0.0f, false));
  if (box_.any() && best.size() == static_cast<std::size_t>(k)) {
    /// Images within the current k-th distance of the query can only improve it.
    double shifts[27][3];
    const int m = image_shifts(q, std::sqrt(set.worstDist()), shifts);
    for (int a = 1; a < m; ++a) {
      const double qs[3] = {q[0] + shifts[a][0], q[1] + shifts[a][1], q[2] + shifts[a][2]};
      index_->findNeighbors(set, qs, nanoflann::SearchParams(32, 0.0f, false));
    }
  }
  for (const auto& [d2, j] : best) {
    const Displacement d = displacement(s, i, j, box_);
    f(j, d.dx, d.dy, d.dz, d.d2);
  }
}

}  // namespace partix
