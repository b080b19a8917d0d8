#include "partix/crowd/plan.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace partix {

double Segment::length() const { return std::hypot(x1 - x0, y1 - y0); }

Nearest nearest_on(const Segment& s, double x, double y) {
  const double ux = s.x1 - s.x0, uy = s.y1 - s.y0, l2 = ux * ux + uy * uy;
  double t = l2 > 0.0 ? ((x - s.x0) * ux + (y - s.y0) * uy) / l2 : 0.0;
  // The ends exactly (x0 + 1 (x1 - x0) need not be x1): two walls meeting
  // at a corner then share the nearest point bit for bit, and it pushes once.
  double px = s.x0, py = s.y0;
  if (t >= 1.0) {
    px = s.x1;
    py = s.y1;
  } else if (t > 0.0) {
    px = s.x0 + t * ux;
    py = s.y0 + t * uy;
  }
  return {px, py, (x - px) * (x - px) + (y - py) * (y - py)};
}

namespace {

double cross(double ax, double ay, double bx, double by, double cx, double cy) {
  return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax);
}

bool on_box(double ax, double ay, double bx, double by, double px, double py) {
  return px >= std::min(ax, bx) && px <= std::max(ax, bx) && py >= std::min(ay, by) && py <= std::max(ay, by);
}

}  // namespace

bool segments_meet(const Segment& a, const Segment& b) {
  const double d1 = cross(b.x0, b.y0, b.x1, b.y1, a.x0, a.y0), d2 = cross(b.x0, b.y0, b.x1, b.y1, a.x1, a.y1);
  const double d3 = cross(a.x0, a.y0, a.x1, a.y1, b.x0, b.y0), d4 = cross(a.x0, a.y0, a.x1, a.y1, b.x1, b.y1);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) return true;
  if (d1 == 0 && on_box(b.x0, b.y0, b.x1, b.y1, a.x0, a.y0)) return true;
  if (d2 == 0 && on_box(b.x0, b.y0, b.x1, b.y1, a.x1, a.y1)) return true;
  if (d3 == 0 && on_box(a.x0, a.y0, a.x1, a.y1, b.x0, b.y0)) return true;
  if (d4 == 0 && on_box(a.x0, a.y0, a.x1, a.y1, b.x1, b.y1)) return true;
  return false;
}

void Plan::add_polyline(const std::vector<double>& xy, bool closed) {
  if (xy.size() % 2 != 0 || xy.size() < 4)
    throw std::invalid_argument("a wall needs an even number of coordinates, at least two points");
  const std::size_t n = xy.size() / 2;
  for (std::size_t k = 0; k + 1 < n; ++k) walls.push_back({xy[2 * k], xy[2 * k + 1], xy[2 * k + 2], xy[2 * k + 3]});
  if (closed && n > 2) walls.push_back({xy[2 * n - 2], xy[2 * n - 1], xy[0], xy[1]});
}

std::vector<double> Plan::bounds() const {
  if (walls.empty() && exits.empty() && doors.empty()) return {0.0, 0.0, 0.0, 0.0};
  double b[4] = {INFINITY, INFINITY, -INFINITY, -INFINITY};
  auto grow = [&](const Segment& s) {
    b[0] = std::min({b[0], s.x0, s.x1});
    b[1] = std::min({b[1], s.y0, s.y1});
    b[2] = std::max({b[2], s.x0, s.x1});
    b[3] = std::max({b[3], s.y0, s.y1});
  };
  for (const Segment& s : walls) grow(s);
  for (const Exit& e : exits) grow(e.line);
  for (const Exit& e : doors) grow(e.line);
  return {b[0], b[1], b[2], b[3]};
}

WallIndex::WallIndex(const std::vector<Segment>& walls, double cell) : walls_(walls), cell_(cell) {
  if (!(cell > 0.0)) throw std::invalid_argument("WallIndex: cell must be > 0");
  if (walls_.empty()) return;
  double xmin = INFINITY, ymin = INFINITY, xmax = -INFINITY, ymax = -INFINITY;
  for (const Segment& s : walls_) {
    xmin = std::min({xmin, s.x0, s.x1});
    ymin = std::min({ymin, s.y0, s.y1});
    xmax = std::max({xmax, s.x0, s.x1});
    ymax = std::max({ymax, s.y0, s.y1});
  }
  // Bins of at least the query reach, and not more than ~4 million of them
  // (a campus at a fine reach gets coarser bins, not a memory blow-up).
  const double span = std::max(xmax - xmin, ymax - ymin);
  cell_ = std::max(cell, span / 2048.0);
  x0_ = xmin - cell_;
  y0_ = ymin - cell_;
  nx_ = static_cast<std::int64_t>(std::floor((xmax - x0_) / cell_)) + 2;
  ny_ = static_cast<std::int64_t>(std::floor((ymax - y0_) / cell_)) + 2;
  const std::size_t cells = static_cast<std::size_t>(nx_ * ny_);
  std::vector<std::uint32_t> count(cells + 1, 0);
  // Each segment goes into the cells of its bounding box that it passes
  // within half a cell diagonal of (a diagonal wall does not fill a square).
  const double reach2 = 0.5 * cell_ * cell_;
  auto visit = [&](auto&& add) {
    for (std::size_t w = 0; w < walls_.size(); ++w) {
      const Segment& s = walls_[w];
      std::int64_t i0 = 0, j0 = 0, i1 = 0, j1 = 0;
      cell_of(std::min(s.x0, s.x1), std::min(s.y0, s.y1), i0, j0);
      cell_of(std::max(s.x0, s.x1), std::max(s.y0, s.y1), i1, j1);
      for (std::int64_t j = j0; j <= j1; ++j)
        for (std::int64_t i = i0; i <= i1; ++i) {
          const double cx = x0_ + (static_cast<double>(i) + 0.5) * cell_,
                       cy = y0_ + (static_cast<double>(j) + 0.5) * cell_;
          if (nearest_on(s, cx, cy).d2 <= reach2 * 1.0000001) add(static_cast<std::size_t>(j * nx_ + i), w);
        }
    }
  };
  visit([&](std::size_t c, std::size_t) { ++count[c + 1]; });
  for (std::size_t c = 0; c < cells; ++c) count[c + 1] += count[c];
  start_ = count;
  list_.resize(start_[cells]);
  visit([&](std::size_t c, std::size_t w) { list_[count[c]++] = static_cast<std::uint32_t>(w); });
}

bool WallIndex::cell_of(double x, double y, std::int64_t& i, std::int64_t& j) const {
  const double fx = std::floor((x - x0_) / cell_), fy = std::floor((y - y0_) / cell_);
  // Far outside: clamped two cells out, where no 3 x 3 block reaches a wall.
  i = static_cast<std::int64_t>(std::clamp(fx, -2.0, static_cast<double>(nx_ + 1)));
  j = static_cast<std::int64_t>(std::clamp(fy, -2.0, static_cast<double>(ny_ + 1)));
  return i >= 0 && i < nx_ && j >= 0 && j < ny_;
}

double WallIndex::nearest_d2(double x, double y, double r2_cap) const {
  double best = r2_cap;
  for_each_near(x, y, cell_, [&](std::size_t, const Nearest& n) { best = std::min(best, n.d2); });
  return best;
}

}  // namespace partix
