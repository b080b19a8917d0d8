#include "partix/crowd/floor_field.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <queue>
#include <stdexcept>
#include <string>
#include <utility>

#include "partix/core/parallel.hpp"

namespace partix {

FloorField::FloorField(const WallIndex& walls, const std::vector<Exit>& exits, const std::vector<double>& bounds,
                       const FloorFieldDesc& d)
    : h_(d.resolution), exits_(exits) {
  if (!(h_ > 0.0)) throw std::invalid_argument("floor field: resolution must be > 0");
  if (exits_.empty()) return;
  x0_ = bounds[0] - d.margin;
  y0_ = bounds[1] - d.margin;
  const double w = bounds[2] + d.margin - x0_, hgt = bounds[3] + d.margin - y0_;
  const double cells = std::ceil(w / h_) * std::ceil(hgt / h_);
  if (!(cells <= static_cast<double>(1 << 28)))
    throw std::invalid_argument("floor field: " + std::to_string(static_cast<long long>(cells)) + " cells of " +
                                std::to_string(h_) + " m over the plan; expected at most 2^28 (a coarser resolution)");
  nx_ = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(w / h_)));
  ny_ = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(hgt / h_)));
  const std::size_t n = static_cast<std::size_t>(nx_ * ny_);
  auto cx = [&](std::int64_t i) { return x0_ + (static_cast<double>(i) + 0.5) * h_; };
  auto cy = [&](std::int64_t j) { return y0_ + (static_cast<double>(j) + 0.5) * h_; };

  // The cells of a segment's bounding box, grown by one.
  auto for_cells_near = [&](const Segment& s, auto&& f) {
    auto index = [&](double v, double o) { return static_cast<std::int64_t>(std::floor((v - o) / h_)); };
    const std::int64_t i0 = std::max<std::int64_t>(0, index(std::min(s.x0, s.x1), x0_) - 1);
    const std::int64_t i1 = std::min<std::int64_t>(nx_ - 1, index(std::max(s.x0, s.x1), x0_) + 1);
    const std::int64_t j0 = std::max<std::int64_t>(0, index(std::min(s.y0, s.y1), y0_) - 1);
    const std::int64_t j1 = std::min<std::int64_t>(ny_ - 1, index(std::max(s.y0, s.y1), y0_) + 1);
    for (std::int64_t j = j0; j <= j1; ++j)
      for (std::int64_t i = i0; i <= i1; ++i) f(i, j);
  };
  // Links cut by walls: bit 0 the link to the right neighbour, bit 1 up.
  std::vector<std::uint8_t> cut(n, 0);
  for (const Segment& s : walls.walls()) {
    for_cells_near(s, [&](std::int64_t i, std::int64_t j) {
      const std::size_t c = static_cast<std::size_t>(j * nx_ + i);
      if (i + 1 < nx_ && segments_meet(s, {cx(i), cy(j), cx(i + 1), cy(j)})) cut[c] |= 1;
      if (j + 1 < ny_ && segments_meet(s, {cx(i), cy(j), cx(i), cy(j + 1)})) cut[c] |= 2;
    });
  }
  // Cost per metre: 1 on open floor, rising to 1 + penalty at a wall.
  std::vector<double> slow(n, 1.0);
  if (d.wall_distance > 0.0 && d.wall_penalty > 0.0 && !walls.empty()) {
    // An index whose cells reach wall_distance (the walls' own may be finer).
    const WallIndex wide(walls.walls(), std::max(walls.cell(), d.wall_distance));
    const double reach = d.wall_distance, r2cap = reach * reach;
    parallel_for(n, kElementGrain, [&](std::size_t b, std::size_t e) {
      for (std::size_t c = b; c < e; ++c) {
        const std::int64_t i = static_cast<std::int64_t>(c) % nx_, j = static_cast<std::int64_t>(c) / nx_;
        const double dw = std::sqrt(wide.nearest_d2(cx(i), cy(j), r2cap));
        const double u = std::max(0.0, 1.0 - dw / d.wall_distance);
        slow[c] = 1.0 + d.wall_penalty * u * u;
      }
    });
  }

  t_.assign(n, kUnreachable);
  owner_.assign(n, -1);
  std::vector<std::uint8_t> known(n, 0);
  using Item = std::pair<double, std::uint32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> heap;
  // Seeds: the cells an exit line passes within one cell of, at their
  // distance to it.
  for (std::size_t k = 0; k < exits_.size(); ++k) {
    const Segment& s = exits_[k].line;
    for_cells_near(s, [&](std::int64_t i, std::int64_t j) {
      const double dist = std::sqrt(nearest_on(s, cx(i), cy(j)).d2);
      if (dist > h_) return;
      const std::size_t c = static_cast<std::size_t>(j * nx_ + i);
      const double t0 = dist * slow[c];
      if (t0 < t_[c]) {
        t_[c] = t0;
        owner_[c] = static_cast<std::int16_t>(k);
        heap.push({t0, static_cast<std::uint32_t>(c)});
      }
    });
  }
  auto linked = [&](std::size_t a, std::size_t b) {
    // a and b adjacent; the link is stored on the lower-left cell.
    const std::size_t lo = std::min(a, b), hi = std::max(a, b);
    return (cut[lo] & (hi == lo + 1 ? 1 : 2)) == 0;
  };
  auto neighbours = [&](std::size_t c, auto&& f) {
    const std::int64_t i = static_cast<std::int64_t>(c) % nx_, j = static_cast<std::int64_t>(c) / nx_;
    if (i > 0 && linked(c, c - 1)) f(c - 1, 0);
    if (i + 1 < nx_ && linked(c, c + 1)) f(c + 1, 0);
    if (j > 0 && linked(c, c - static_cast<std::size_t>(nx_))) f(c - static_cast<std::size_t>(nx_), 1);
    if (j + 1 < ny_ && linked(c, c + static_cast<std::size_t>(nx_))) f(c + static_cast<std::size_t>(nx_), 1);
  };
  // The first-order upwind update from the known neighbours of c.
  auto update = [&](std::size_t c) {
    double a = kUnreachable, b = kUnreachable;
    int own_a = -1, own_b = -1;
    neighbours(c, [&](std::size_t q, int axis) {
      if (!known[q]) return;
      double& m = axis == 0 ? a : b;
      int& o = axis == 0 ? own_a : own_b;
      if (t_[q] < m) {
        m = t_[q];
        o = owner_[q];
      }
    });
    const double sh = slow[c] * h_;
    double t;
    if (std::abs(a - b) >= sh || !std::isfinite(a) || !std::isfinite(b))
      t = std::min(a, b) + sh;
    else
      t = 0.5 * (a + b + std::sqrt(2.0 * sh * sh - (a - b) * (a - b)));
    if (t < t_[c]) {
      t_[c] = t;
      owner_[c] = static_cast<std::int16_t>(a <= b ? own_a : own_b);
      heap.push({t, static_cast<std::uint32_t>(c)});
    }
  };
  while (!heap.empty()) {
    const auto [t, c32] = heap.top();
    heap.pop();
    const std::size_t c = c32;
    if (known[c] || t > t_[c]) continue;
    known[c] = 1;
    neighbours(c, [&](std::size_t q, int) {
      if (!known[q]) update(q);
    });
  }

  // Directions down the gradient, from the lower linked neighbour on each
  // axis; a seed cell (no lower neighbour) points at its exit line.
  dir_.assign(2 * n, 0.0f);
  parallel_for(n, kElementGrain, [&](std::size_t b, std::size_t e) {
    for (std::size_t c = b; c < e; ++c) {
      if (!std::isfinite(t_[c])) continue;
      double g[2] = {0.0, 0.0};
      neighbours(c, [&](std::size_t q, int axis) {
        const double drop = (t_[c] - t_[q]) / h_;  // > 0: q is downhill
        const double sign = (q > c) ? 1.0 : -1.0;
        if (drop > std::abs(g[axis])) g[axis] = sign * drop;
      });
      double len = std::hypot(g[0], g[1]);
      if (!(len > 0.0) && owner_[c] >= 0) {
        const std::int64_t i = static_cast<std::int64_t>(c) % nx_, j = static_cast<std::int64_t>(c) / nx_;
        const Nearest p = nearest_on(exits_[static_cast<std::size_t>(owner_[c])].line, cx(i), cy(j));
        g[0] = p.px - cx(i);
        g[1] = p.py - cy(j);
        len = std::hypot(g[0], g[1]);
      }
      if (!(len > 0.0)) continue;
      dir_[2 * c] = static_cast<float>(g[0] / len);
      dir_[2 * c + 1] = static_cast<float>(g[1] / len);
    }
  });
}

bool FloorField::cell(double x, double y, std::int64_t& c) const {
  if (t_.empty()) return false;
  const double fx = std::floor((x - x0_) / h_), fy = std::floor((y - y0_) / h_);
  if (!(fx >= 0.0 && fy >= 0.0 && fx < static_cast<double>(nx_) && fy < static_cast<double>(ny_))) return false;
  c = static_cast<std::int64_t>(fy) * nx_ + static_cast<std::int64_t>(fx);
  return true;
}

double FloorField::cost(double x, double y) const {
  std::int64_t c = 0;
  return cell(x, y, c) ? t_[static_cast<std::size_t>(c)] : kUnreachable;
}

int FloorField::exit_of(double x, double y) const {
  std::int64_t c = 0;
  return cell(x, y, c) ? owner_[static_cast<std::size_t>(c)] : -1;
}

void FloorField::direction(double x, double y, double& ex, double& ey) const {
  ex = ey = 0.0;
  std::int64_t c = 0;
  if (cell(x, y, c)) {
    ex = dir_[2 * static_cast<std::size_t>(c)];
    ey = dir_[2 * static_cast<std::size_t>(c) + 1];
    return;
  }
  double best = kUnreachable;
  for (const Exit& e : exits_) {
    const Nearest p = nearest_on(e.line, x, y);
    if (p.d2 < best) {
      best = p.d2;
      ex = p.px - x;
      ey = p.py - y;
    }
  }
  const double len = std::hypot(ex, ey);
  if (len > 0.0) {
    ex /= len;
    ey /= len;
  } else {
    ex = ey = 0.0;
  }
}

}  // namespace partix
