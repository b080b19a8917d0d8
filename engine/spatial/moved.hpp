#pragma once
// Whether any particle has moved farther than a limit since a saved copy
// of the positions: the staleness test of the skin policies.
#include <algorithm>
#include <cstdint>
#include <vector>

#include "partix/core/parallel.hpp"
#include "partix/spatial/neighbor_types.hpp"

namespace partix::detail {

// x0 holds 3 blocks of now.n doubles. Minimum image on wrapped axes, so a
// particle wrapped across a face has not "moved" a box length.
inline bool moved_beyond(const PointsView& now, const std::vector<double>& x0, double limit, const PeriodicBox& box) {
  const std::size_t n = now.n;
  if (x0.size() != 3 * n) return true;
  const PointsView old{x0.data(), n, n};
  const double limit2 = limit * limit;
  const std::size_t blocks = (n + kReduceBlock - 1) / kReduceBlock;
  // Any-of is exact whatever the order: one flag per block.
  std::vector<std::uint8_t> moved(blocks, 0);
  parallel_for(blocks, 1, [&](std::size_t b0, std::size_t b1) {
    for (std::size_t b = b0; b < b1; ++b)
      for (std::size_t i = b * kReduceBlock; i < std::min(n, (b + 1) * kReduceBlock); ++i) {
        double d2 = 0.0;
        for (int c = 0; c < 3; ++c) {
          double d = now(i, c) - old(i, c);
          if (box.wrap[c]) d = min_image(d, box.length(c), 1.0 / box.length(c));
          d2 += d * d;
        }
        if (d2 > limit2) moved[b] = 1;
      }
  });
  return std::any_of(moved.begin(), moved.end(), [](std::uint8_t m) { return m != 0; });
}

// Copies the positions of p into 3 blocks of p.n doubles.
inline void save_positions(const PointsView& p, std::vector<double>& x0) {
  x0.resize(3 * p.n);
  parallel_for(p.n, kElementGrain, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i)
      for (int c = 0; c < 3; ++c) x0[static_cast<std::size_t>(c) * p.n + i] = p(i, c);
  });
}

}  // namespace partix::detail
