#pragma once
/// \file
/// A floor field: the travel time (in metres at unit speed) from every
/// point of a plan to its nearest exit, around the walls, by fast marching
/// (Sethian 1996) on a square grid, and the walking direction it gives
/// (down its gradient). Computed once; agents read their cell's direction.
///
/// Walls are thin: the grid link between two cell centres is cut where a
/// wall crosses it, so a wall stops the front at any resolution. Near a
/// wall the front slows (the cost per metre rises toward 1 + penalty at the
/// wall, over `wall_distance`), so that routes keep off the walls and round
/// corners instead of grazing them, as people do.
#include <cstdint>
#include <limits>
#include <vector>

#include "partix/crowd/plan.hpp"

namespace partix {

struct FloorFieldDesc {
  double resolution = 0.1;     ///< cell size, m
  double wall_distance = 0.5;  ///< m over which walls slow the front (0: no slowing)
  double wall_penalty = 2.0;   ///< extra cost per metre at a wall, relative to open floor
  double margin = 2.0;         ///< m of floor around the bounds given
};

class FloorField {
 public:
  FloorField() = default;
  /// bounds {xmin, ymin, xmax, ymax}: the region to cover (grown by
  /// margin). Throws std::invalid_argument for more than 2^28 cells.
  FloorField(const WallIndex& walls, const std::vector<Exit>& exits, const std::vector<double>& bounds,
             const FloorFieldDesc& d);
  bool empty() const { return t_.empty(); }
  std::int64_t nx() const { return nx_; }
  std::int64_t ny() const { return ny_; }
  double resolution() const { return h_; }
  double x0() const { return x0_; }
  double y0() const { return y0_; }
  /// Travel cost to the nearest exit from the cell holding (x, y):
  /// infinity where no exit can be reached, or outside the grid.
  double cost(double x, double y) const;
  /// The walking direction at (x, y) (unit; zero where none is known).
  /// Outside the grid: straight toward the nearest point of the nearest
  /// exit line.
  void direction(double x, double y, double& ex, double& ey) const;
  /// Index of the exit nearest to the cell (its front reached it first), -1 if none.
  int exit_of(double x, double y) const;
  std::size_t bytes() const { return 8 * t_.capacity() + 4 * dir_.capacity() + 2 * owner_.capacity(); }
  static constexpr double kUnreachable = std::numeric_limits<double>::infinity();

 private:
  double x0_ = 0.0, y0_ = 0.0, h_ = 1.0;
  std::int64_t nx_ = 0, ny_ = 0;
  std::vector<double> t_{};
  std::vector<float> dir_{};  ///< two per cell
  std::vector<std::int16_t> owner_{};
  std::vector<Exit> exits_{};
  bool cell(double x, double y, std::int64_t& c) const;
};

}  // namespace partix
