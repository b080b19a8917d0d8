#pragma once
// Axis-aligned bounding box of a set of points, by a parallel reduction.
// Min and max are exact, so the result does not depend on the thread count.
#include <algorithm>
#include <array>
#include <limits>
#include <vector>

#include "partix/core/parallel.hpp"
#include "partix/spatial/neighbor_types.hpp"

namespace partix {

struct Bounds {
  std::array<double, 3> lo{};
  std::array<double, 3> hi{};
};

inline Bounds bounding_box(const PointsView& p) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const std::size_t blocks = (p.n + kReduceBlock - 1) / kReduceBlock;
  std::vector<Bounds> part(blocks, Bounds{{kInf, kInf, kInf}, {-kInf, -kInf, -kInf}});
  parallel_for(blocks, 1, [&](std::size_t b0, std::size_t b1) {
    for (std::size_t b = b0; b < b1; ++b)
      for (std::size_t i = b * kReduceBlock; i < std::min(p.n, (b + 1) * kReduceBlock); ++i)
        for (int c = 0; c < 3; ++c) {
          part[b].lo[c] = std::min(part[b].lo[c], p(i, c));
          part[b].hi[c] = std::max(part[b].hi[c], p(i, c));
        }
  });
  Bounds out{{kInf, kInf, kInf}, {-kInf, -kInf, -kInf}};
  for (const Bounds& b : part)
    for (int c = 0; c < 3; ++c) {
      out.lo[c] = std::min(out.lo[c], b.lo[c]);
      out.hi[c] = std::max(out.hi[c], b.hi[c]);
    }
  return out;
}

}  // namespace partix
