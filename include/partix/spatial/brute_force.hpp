#pragma once
/// \file
/// The reference every neighbour structure is tested against: all pairs, in
/// index order, with exactly the rule of neighbor_types.hpp. O(n) per query.
#include <algorithm>
#include <cstdint>
#include <tuple>
#include <vector>

#include "partix/spatial/neighbor_types.hpp"

namespace partix {

template <class F>
void brute_force_radius(const PointsView& p, std::size_t i, double r, const PeriodicBox& box, F&& f) {
  const double r2 = r * r;
  for (std::size_t j = 0; j < p.n; ++j) {
    if (j == i) continue;
    const Displacement d = displacement(p, i, j, box);
    if (d.d2 <= r2) f(static_cast<std::uint32_t>(j), d.dx, d.dy, d.dz, d.d2);
  }
}

/// The k nearest of i, in (d2, j) order.
template <class F>
void brute_force_nearest(const PointsView& p, std::size_t i, int k, const PeriodicBox& box, F&& f) {
  std::vector<std::pair<double, std::uint32_t>> all;
  for (std::size_t j = 0; j < p.n; ++j)
    if (j != i) all.emplace_back(displacement(p, i, j, box).d2, static_cast<std::uint32_t>(j));
  const std::size_t m = std::min(all.size(), static_cast<std::size_t>(k));
  std::partial_sort(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(m), all.end());
  for (std::size_t q = 0; q < m; ++q) {
    const Displacement d = displacement(p, i, all[q].second, box);
    f(all[q].second, d.dx, d.dy, d.dz, d.d2);
  }
}

}  // namespace partix
