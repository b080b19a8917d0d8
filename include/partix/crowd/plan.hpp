#pragma once
/// \file
/// A building plan for crowds: walls as straight segments in the xy plane
/// (metres), named exits as segments agents leave through, and a spatial
/// index over the walls so that a query costs the same in a room and in a
/// campus.
#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

namespace partix {

struct Segment {
  double x0 = 0.0, y0 = 0.0, x1 = 0.0, y1 = 0.0;
  double length() const;
};

/// The point of s nearest to (x, y), and its squared distance.
struct Nearest {
  double px, py, d2;
};
Nearest nearest_on(const Segment& s, double x, double y);
/// Whether the closed segments a and b share a point (touching counts).
bool segments_meet(const Segment& a, const Segment& b);

struct Exit {
  std::string name;
  Segment line;  ///< agents whose disc touches it leave the simulation
};

struct Plan {
  std::vector<Segment> walls{};
  std::vector<Exit> exits{};
  /// Named segments agents pass through (a room's door, a corridor's
  /// cross-section): the crowd kernel counts who crosses them, when and
  /// which way. They neither stop nor remove anyone.
  std::vector<Exit> doors{};
  /// Appends the polyline through points (x0, y0, x1, y1, ...), closed
  /// back to its first point when closed is set.
  void add_polyline(const std::vector<double>& xy, bool closed);
  /// Bounding box of walls and exits: {xmin, ymin, xmax, ymax} (empty plan: all zero).
  std::vector<double> bounds() const;
};

/// Walls binned in a uniform grid of square cells; each segment is listed
/// in every cell its bounding box touches.
class WallIndex {
 public:
  WallIndex() = default;
  /// cell: the bin size; queries within this reach look at 3 x 3 cells.
  WallIndex(const std::vector<Segment>& walls, double cell);
  bool empty() const { return walls_.empty(); }
  const std::vector<Segment>& walls() const { return walls_; }
  double cell() const { return cell_; }
  /// f(index, nearest) for every wall within distance r of (x, y), in
  /// increasing index order (each once); r at most cell().
  template <class F>
  void for_each_near(double x, double y, double r, F&& f) const;
  /// Squared distance to the nearest wall within cell(), else r2_cap.
  double nearest_d2(double x, double y, double r2_cap) const;
  std::size_t bytes() const { return 4 * (start_.capacity() + list_.capacity()) + 32 * walls_.capacity(); }

 private:
  std::vector<Segment> walls_{};
  double cell_ = 1.0, x0_ = 0.0, y0_ = 0.0;
  std::int64_t nx_ = 0, ny_ = 0;
  std::vector<std::uint32_t> start_{}, list_{};
  bool cell_of(double x, double y, std::int64_t& i, std::int64_t& j) const;
};

template <class F>
void WallIndex::for_each_near(double x, double y, double r, F&& f) const {
  if (walls_.empty()) return;
  std::int64_t ci = 0, cj = 0;
  cell_of(x, y, ci, cj);
  const double r2 = r * r;
  // A segment is listed in every cell it crosses: the 3 x 3 block's lists
  // are merged, sorted and deduplicated, so that each wall is visited once
  // and in increasing index order whatever the cell layout (the forces
  // then sum in one order). The scratch is per thread and reused.
  thread_local std::vector<std::uint32_t> seen;
  seen.clear();
  for (std::int64_t j = std::max<std::int64_t>(cj - 1, 0); j <= std::min(cj + 1, ny_ - 1); ++j)
    for (std::int64_t i = std::max<std::int64_t>(ci - 1, 0); i <= std::min(ci + 1, nx_ - 1); ++i) {
      const std::size_t c = static_cast<std::size_t>(j * nx_ + i);
      seen.insert(seen.end(), list_.begin() + start_[c], list_.begin() + start_[c + 1]);
    }
  std::sort(seen.begin(), seen.end());
  seen.erase(std::unique(seen.begin(), seen.end()), seen.end());
  for (std::uint32_t w : seen) {
    const Nearest n = nearest_on(walls_[w], x, y);
    if (n.d2 <= r2) f(static_cast<std::size_t>(w), n);
  }
}

}  // namespace partix
