#pragma once
/// \file
/// The one neighbour interface kernels call. Whichever structure answers
/// (uniform grid, k-d tree, or a cached Verlet list over the grid), a kernel
/// asks the same two questions, for particle i of the state it was given:
///
///   nb.for_each(points, i, r, f);          // every j != i with d2 <= r*r
///   nb.for_each_nearest(points, i, k, f);  // the k nearest by (d2, j)
///
/// and f(j, dx, dy, dz, d2) is called once per neighbour, d = x_j - x_i
/// (minimum image on periodic axes; rule in neighbor_types.hpp). f is a
/// template argument inlined into the structure's loop: the only dispatch
/// is one switch per query, never a virtual call per pair.
///
/// Answers are exact for the positions of the last update() and for any
/// state in which no particle has moved more than `skin` since (integrator
/// stages, with NeighborDesc::skin set); with skin 0 a stage at moved
/// positions sees the pairs of the step's start, measured at its own
/// positions.
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "partix/spatial/kdtree.hpp"
#include "partix/spatial/neighbor_types.hpp"
#include "partix/spatial/uniform_grid.hpp"
#include "partix/spatial/verlet_list.hpp"

namespace partix {

class Neighbors {
 public:
  /// prefer_kdtree: some kernel declared Spatial::KdTree. Throws
  /// std::invalid_argument when the choice cannot answer the needs.
  Neighbors(const NeighborDesc& desc, const NeighborNeeds& needs, bool prefer_kdtree);

  NeighborMethod method() const { return method_; }
  const std::string& reason() const { return reason_; }
  bool verlet() const { return desc_.verlet_list; }
  const NeighborNeeds& needs() const { return needs_; }
  const NeighborDesc& desc() const { return desc_; }

  /// Brings the structure up to date with p (the store's positions):
  /// rebuilt when forced, when the store moved or resized, or when stale
  /// under the skin policy. Returns whether it rebuilt.
  bool update(const PointsView& p, bool force);
  /// Permutation into cell order (new i = old perm[i]) for p.
  std::vector<std::uint32_t> cell_order(const PointsView& p);

  template <class F>
  void for_each(const PointsView& s, std::size_t i, double r, F&& f) const {
    if (desc_.verlet_list)
      verlet_.for_each_neighbor(s, i, r, f);
    else if (method_ == NeighborMethod::Grid)
      grid_.for_each_neighbor(s, i, r, f);
    else
      kdtree_->for_each_neighbor(s, i, r, f);
  }

  /// for_each over the neighbours j with keep(j) only (a kernel that
  /// visits each pair once, from one side): a Verlet list tests keep
  /// before it measures the pair.
  template <class Keep, class F>
  void for_each_if(const PointsView& s, std::size_t i, double r, Keep&& keep, F&& f) const {
    if (desc_.verlet_list) {
      verlet_.for_each_neighbor_if(s, i, r, keep, f);
      return;
    }
    for_each(s, i, r, [&](std::size_t j, double dx, double dy, double dz, double d2) {
      if (keep(j)) f(j, dx, dy, dz, d2);
    });
  }

  /// Only where some kernel declared k > 0 (the k-d tree is then built).
  template <class F>
  void for_each_nearest(const PointsView& s, std::size_t i, int k, F&& f) const {
    kdtree_->for_each_nearest(s, i, k, f);
  }

  /// The positions the structure was last built from (3 blocks of n), for
  /// a checkpoint; empty when it is rebuilt every step anyway (a grid, a
  /// k-d tree without skin) or was never built.
  std::vector<double> reference_positions() const;
  /// Rebuilds the structure exactly as it was built from x0 (a
  /// reference_positions() of the same particles in the same order), then
  /// treats the store's current points p as what it serves.
  void restore(const PointsView& p, std::vector<double> x0);

  const UniformGrid& grid() const { return grid_; }
  std::int64_t builds() const { return builds_; }
  /// Bytes held by the structures, per particle of the last update.
  double bytes_per_particle() const;
  /// One line for `partix info`: structure, why, memory.
  std::string describe() const;

 private:
  bool stale(const PointsView& p) const;
  void build(const PointsView& p);
  double reach() const { return needs_.radius + desc_.skin; }

  NeighborDesc desc_;
  NeighborNeeds needs_;
  NeighborMethod method_ = NeighborMethod::Grid;
  std::string reason_;
  UniformGrid grid_{};
  std::unique_ptr<KdTree> kdtree_{};
  VerletList verlet_{};
  PointsView built_{};
  std::vector<double> x0_{};        ///< k-d tree with a skin: positions at its build
  std::vector<double> restored_{};  ///< the positions a restore() built from
  std::int64_t builds_ = 0;
};

}  // namespace partix
