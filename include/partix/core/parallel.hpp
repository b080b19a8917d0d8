#pragma once
/// \file
/// Parallel helpers. All global sums go through deterministic_sum, whose
/// block boundaries depend only on n (never on the thread count), so a run
/// gives the same bits with 1 thread or many.
#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/parallel_for.h>

#include <array>
#include <cstddef>
#include <vector>

namespace partix {

/// Element-wise loops over particle arrays: at ~1 ns per element, 4096
/// elements keep each task well above TBB's ~1 us scheduling cost.
inline constexpr std::size_t kElementGrain = 4096;
/// Fixed block of a deterministic reduction (independent of threads).
inline constexpr std::size_t kReduceBlock = 2048;

template <class F>
void parallel_for(std::size_t n, std::size_t grain, F&& body) {
  if (n == 0) return;
  if (n <= grain) {
    body(std::size_t{0}, n);
    return;
  }
  oneapi::tbb::parallel_for(oneapi::tbb::blocked_range<std::size_t>(0, n, grain),
                            [&](const oneapi::tbb::blocked_range<std::size_t>& r) { body(r.begin(), r.end()); });
}

/// Sums K values per element: term(i, out) adds element i's terms to out.
/// Blocks of kReduceBlock are summed in index order, then blocks in order.
template <std::size_t K, class F>
std::array<double, K> deterministic_sum(std::size_t n, F&& term) {
  const std::size_t blocks = (n + kReduceBlock - 1) / kReduceBlock;
  std::vector<std::array<double, K>> partial(blocks);
  parallel_for(blocks, 1, [&](std::size_t b0, std::size_t b1) {
    for (std::size_t b = b0; b < b1; ++b) {
      std::array<double, K> acc{};
      const std::size_t end = std::min(n, (b + 1) * kReduceBlock);
      for (std::size_t i = b * kReduceBlock; i < end; ++i) term(i, acc);
      partial[b] = acc;
    }
  });
  std::array<double, K> total{};
  for (const auto& p : partial)
    for (std::size_t k = 0; k < K; ++k) total[k] += p[k];
  return total;
}

inline double deterministic_sum(std::size_t n, auto&& term) {
  return deterministic_sum<1>(n, [&](std::size_t i, std::array<double, 1>& acc) { acc[0] += term(i); })[0];
}

/// Exclusive prefix sum of counts (in place), returns the total. Parallel
/// over fixed blocks, so the result is identical for any thread count.
std::size_t exclusive_scan(std::vector<std::size_t>& counts);

}  // namespace partix
