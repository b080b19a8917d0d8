#pragma once
// Whole-state vector algebra: Eigen array maps over segments of the 3*stride
// blocks, segments spread over TBB tasks (each element written by one task,
// so the result is the same for any thread count).
#include <Eigen/Core>

#include "../core/simd.hpp"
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

// out = base + c[0] in[0] + c[1] in[1] + ... over [b, b + m) (base null: 0),
// in blocks of 8 lanes held in registers: one pass over memory and no
// expression set-up per term, which for a few-body state (24 doubles) cost
// more than the arithmetic. The operations are those of out = base, then
// out += c_j * in_j for j in order, lane for lane, so the bits are too.
inline void combine(double* out, const double* base, const double* const* in, const double* c, int terms, std::size_t b,
                    std::size_t m) {
  constexpr std::size_t kLanes = 8;
  const std::size_t e = b + m, whole = b + m / kLanes * kLanes;
  for (std::size_t i = b; i < whole; i += kLanes) {
    double acc[kLanes];
    for (std::size_t l = 0; l < kLanes; ++l) acc[l] = base ? base[i + l] : 0.0;
    for (int j = 0; j < terms; ++j) {
      const double cj = c[j], *p = in[j] + i;
      for (std::size_t l = 0; l < kLanes; ++l) acc[l] += cj * p[l];
    }
    for (std::size_t l = 0; l < kLanes; ++l) out[i + l] = acc[l];
  }
  for (std::size_t i = whole; i < e; ++i) {
    double acc = base ? base[i] : 0.0;
    for (int j = 0; j < terms; ++j) acc += c[j] * in[j][i];
    out[i] = acc;
  }
}

// The pass of a step that writes the new state into the spare blocks
// (PhaseSpace x, v apart from x0, v0). An ordinary store first reads every
// line it writes, which is all the traffic the commit-or-keep step adds
// over an in-place update; on states larger than the caches the stores are
// non-temporal instead (the lines would leave the cache anyway). The
// arithmetic is the same lane for lane as the Eigen expressions, so the
// bits are too. len is a multiple of 8 (3 * stride, stride a multiple of
// 8) and segments start on 64-byte lines.
using Lanes = simd::Native<double>;
inline constexpr std::size_t kStreamBytes = std::size_t{8} << 20;

template <bool kStream>
struct Put {
  static constexpr bool stream = kStream;
  void operator()(double* p, Lanes v) const {
    if constexpr (kStream)
      v.stream(p);
    else
      v.store(p);
  }
};

inline Lanes at(const double* p, std::size_t i) { return Lanes::load(p + i); }
inline Lanes splat(double x) { return Lanes::set1(x); }

// body(i, put) for each lane block i; put(p + i, value) stores.
template <class Body>
void new_state_pass(std::size_t len, bool out_of_place, Body&& body) {
  auto run = [&](auto put) {
    for_segments(len, [&](std::size_t b, Eigen::Index m) {
      const std::size_t e = b + static_cast<std::size_t>(m);
      for (std::size_t i = b; i < e; i += Lanes::kLanes) body(i, put);
      if constexpr (decltype(put)::stream) simd::fence();
    });
  };
  if (out_of_place && len * sizeof(double) >= kStreamBytes)
    run(Put<true>{});
  else
    run(Put<false>{});
}

}  // namespace partix::detail
