#pragma once
// Pieces every Barnes-Hut walk of the octree shares (gravity, Coulomb).
#include <algorithm>
#include <cstdint>
#include <vector>

#include "partix/spatial/octree.hpp"

namespace partix::detail {

// Squared distance from a point to a box (0 inside).
inline double box_dist2(const double* p, const double* lo, const double* hi) {
  double d2 = 0.0;
  for (int d = 0; d < 3; ++d) {
    const double e = std::max({lo[d] - p[d], 0.0, p[d] - hi[d]});
    d2 += e * e;
  }
  return d2;
}

// Groups: the largest nodes holding at most `size` particles (or leaves),
// in node order. Bigger groups share one walk among more targets at the
// price of longer lists; see bench_gravity for the trade-off.
inline std::vector<std::uint32_t> find_groups(const Octree& t, std::uint32_t size) {
  std::vector<std::uint32_t> groups;
  const auto& nodes = t.nodes();
  for (std::uint32_t k = 0; k < nodes.size();) {
    if (nodes[k].leaf || nodes[k].end - nodes[k].begin <= size) {
      groups.push_back(k);
      k = nodes[k].next;
    } else {
      ++k;
    }
  }
  return groups;
}

}  // namespace partix::detail
