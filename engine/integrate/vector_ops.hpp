#pragma once
// Whole-state vector algebra: Eigen array maps over segments of the 3*stride
// blocks, segments spread over TBB tasks (each element written by one task,
// so the result is the same for any thread count).
#include <Eigen/Core>

#include "partix/core/parallel.hpp"

namespace partix::detail {

using Seg = Eigen::Map<Eigen::ArrayXd, Eigen::Aligned64>;
using CSeg = Eigen::Map<const Eigen::ArrayXd, Eigen::Aligned64>;

// Segments start on multiples of kElementGrain (a multiple of 8 doubles),
// so each map starts on a 64-byte line.
template <class F>
void for_segments(std::size_t len, F&& f) {
  const std::size_t chunks = (len + kElementGrain - 1) / kElementGrain;
  parallel_for(chunks, 1, [&](std::size_t c0, std::size_t c1) {
    const std::size_t b = c0 * kElementGrain;
    const std::size_t e = std::min(len, c1 * kElementGrain);
    f(b, static_cast<Eigen::Index>(e - b));
  });
}

inline Seg seg(double* p, std::size_t b, Eigen::Index m) { return Seg(p + b, m); }
inline CSeg seg(const double* p, std::size_t b, Eigen::Index m) { return CSeg(p + b, m); }

}  // namespace partix::detail
