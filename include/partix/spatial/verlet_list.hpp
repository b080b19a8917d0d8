#pragma once
/// \file
/// Cached (Verlet) neighbour list, as LAMMPS and HOOMD-blue keep one: the
/// candidates of each particle within r + skin, found once through the grid
/// and reused until some particle has moved more than skin / 2 since (then
/// no pair can have closed from beyond r + skin to within r). Each query
/// still applies the exact rule (d2 <= r2) to the positions asked for.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "partix/spatial/neighbor_types.hpp"
#include "partix/spatial/uniform_grid.hpp"

namespace partix {

class VerletList {
 public:
  /// grid must have been built over p with cells of at least r + skin.
  void build(const UniformGrid& grid, const PointsView& p, double r, double skin, const PeriodicBox& box);
  /// True when some particle of p has moved more than skin / 2 since the
  /// build (minimum image on wrapped axes), or the particle count changed.
  bool stale(const PointsView& p) const;

  template <class F>
  void for_each_neighbor(const PointsView& s, std::size_t i, double r, F&& f) const {
    for_each_neighbor_if(
        s, i, r, [](std::size_t) { return true; }, f);
  }
  /// Only the candidates j with keep(j), tested before their displacement.
  template <class Keep, class F>
  void for_each_neighbor_if(const PointsView& s, std::size_t i, double r, Keep&& keep, F&& f) const {
    const double r2 = r * r;
    const BoxImage box(box_);
    for (std::size_t k = offset_[i]; k < offset_[i + 1]; ++k) {
      const std::uint32_t j = list_[k];
      if (!keep(j)) continue;
      const Displacement d = displacement(s, i, j, box);
      if (d.d2 <= r2) f(j, d.dx, d.dy, d.dz, d.d2);
    }
  }

  /// Positions at the build (3 blocks of n): what a checkpoint keeps.
  const std::vector<double>& reference() const { return x0_; }
  std::size_t size() const { return offset_.empty() ? 0 : offset_.size() - 1; }
  std::size_t pairs() const { return list_.size(); }
  std::size_t bytes() const { return 8 * offset_.capacity() + 4 * list_.capacity() + 8 * x0_.capacity(); }

 private:
  std::vector<std::size_t> offset_{};  ///< list_ range of each particle
  std::vector<std::uint32_t> list_{};  ///< candidates, each particle's in the grid's visiting order
  std::vector<double> x0_{};           ///< positions at the build, 3 blocks of n
  double skin_ = 0.0;
  PeriodicBox box_{};
};

}  // namespace partix
