#include "partix/spatial/uniform_grid.hpp"

#include <oneapi/tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "bounding_box.hpp"
#include "partix/core/parallel.hpp"

namespace partix {
namespace {

// The finaliser of splitmix64 (Steele, Lea & Flood 2014) as a hash of cell
// coordinates: cheap, and every input bit reaches every output bit.
constexpr std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// Cells a hair wider than asked: floor() of positions near a boundary may
// round either way, and a cell narrower than the cutoff by one ulp could
// lose a pair at exactly r.
constexpr double kSideMargin = 1.0 + 1e-9;
// Particles per counting-sort chunk: each chunk keeps a histogram of every
// cell, so chunks are few (one per thread) and large.
constexpr std::size_t kSortChunk = 16384;
constexpr std::size_t kMaxSortChunks = 16;
// Cell-wise passes of the sort touch ~chunks counters per cell (a few ns):
// 4096 cells per task stay well above TBB's scheduling cost.
constexpr std::size_t kCellGrain = 4096;

std::size_t next_pow2(std::size_t v) {
  std::size_t p = 1;
  while (p < v) p <<= 1;
  return p;
}

}  // namespace

std::int64_t UniformGrid::coord(double x, int c) const {
  // Clamped in double first: a far-away point must not overflow the cast.
  const double t = std::clamp(std::floor((x - lo_[c]) * inv_side_[c]), -0x1p60, 0x1p60);
  std::int64_t v = static_cast<std::int64_t>(t);
  if (box_.wrap[c]) {
    v %= dims_[c];
    return v < 0 ? v + dims_[c] : v;
  }
  if (mode_ == Mode::Dense) v = std::clamp<std::int64_t>(v, 0, dims_[c] - 1);
  return v;
}

std::uint32_t UniformGrid::key(std::int64_t ix, std::int64_t iy, std::int64_t iz) const {
  if (mode_ == Mode::Dense) return static_cast<std::uint32_t>(ix + dims_[0] * (iy + dims_[1] * iz));
  const auto u = [](std::int64_t v) { return static_cast<std::uint64_t>(v); };
  // Row hashed, x added: neighbouring cells of a row land in consecutive buckets.
  return static_cast<std::uint32_t>((u(ix) + splitmix64(u(iy) ^ splitmix64(u(iz)))) & hash_mask_);
}

int UniformGrid::axis_cells(int axis, std::int64_t c, std::int64_t out[3]) const {
  const std::int64_t d = dims_[axis];
  if (box_.wrap[axis]) {
    // Fewer than 3 cells: every cell once, never the same cell twice.
    if (d < 3) {
      for (std::int64_t k = 0; k < d; ++k) out[k] = k;
      return static_cast<int>(d);
    }
    out[0] = c == 0 ? d - 1 : c - 1;
    out[1] = c;
    out[2] = c == d - 1 ? 0 : c + 1;
    return 3;
  }
  const std::int64_t lo = mode_ == Mode::Dense ? std::max<std::int64_t>(c - 1, 0) : c - 1;
  const std::int64_t hi = mode_ == Mode::Dense ? std::min<std::int64_t>(c + 1, d - 1) : c + 1;
  int m = 0;
  for (std::int64_t k = lo; k <= hi; ++k) out[m++] = k;
  return m;
}

void UniformGrid::build(const PointsView& p, double cell_min, const PeriodicBox& box, std::size_t max_cells) {
  if (!(cell_min > 0.0) || !std::isfinite(cell_min)) throw std::invalid_argument("grid cell size must be > 0");
  const std::size_t n = p.n;
  box_ = box;
  const Bounds bb = bounding_box(p);
  const double side_min = cell_min * kSideMargin;
  double total = 1.0;
  for (int c = 0; c < 3; ++c) {
    if (box.wrap[c]) {
      const double len = box.length(c);
      if (!(len > 0.0)) throw std::invalid_argument("periodic box: hi must exceed lo on wrapped axes");
      dims_[c] = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::min(std::floor(len / side_min), 0x1p40)));
      side_[c] = len / static_cast<double>(dims_[c]);
      lo_[c] = box.lo[c];
      box_len_[c] = len;
      inv_len_[c] = 1.0 / len;
    } else {
      const double extent = n ? bb.hi[c] - bb.lo[c] : 0.0;
      dims_[c] = static_cast<std::int64_t>(std::min(std::floor(extent / side_min), 0x1p40)) + 1;
      side_[c] = side_min;
      lo_[c] = n ? bb.lo[c] : 0.0;
      box_len_[c] = 0.0;
      inv_len_[c] = 0.0;
    }
    inv_side_[c] = 1.0 / side_[c];
    total *= static_cast<double>(dims_[c]);
  }
  const std::size_t cap = max_cells ? max_cells : std::max<std::size_t>(2 * n, 4096);
  if (total > static_cast<double>(cap)) {
    mode_ = Mode::Hashed;
    // At most one bucket per particle on average suffices: occupied cells
    // are fewer than particles, and the histograms scale with buckets.
    const std::size_t buckets = next_pow2(std::max<std::size_t>(n, 64));
    hash_mask_ = static_cast<std::uint32_t>(buckets - 1);
    start_.assign(buckets + 1, 0);
  } else {
    mode_ = Mode::Dense;
    start_.assign(static_cast<std::size_t>(total) + 1, 0);
  }
  counting_sort(p);
}

void UniformGrid::counting_sort(const PointsView& p) {
  const std::size_t n = p.n, cells = start_.size() - 1;
  key_.resize(n);
  index_.resize(n);
  parallel_for(n, kElementGrain, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) key_[i] = key(coord(p(i, 0), 0), coord(p(i, 1), 1), coord(p(i, 2), 2));
  });
  // A stable sort has one possible result, so the chunk count may follow
  // the thread count without changing a single bit of the output.
  const std::size_t threads = static_cast<std::size_t>(oneapi::tbb::this_task_arena::max_concurrency());
  const std::size_t chunks = std::clamp<std::size_t>(std::min(n / kSortChunk, threads), 1, kMaxSortChunks);
  const std::size_t chunk_len = (n + chunks - 1) / chunks;
  hist_.assign(chunks * cells, 0);
  parallel_for(chunks, 1, [&](std::size_t c0, std::size_t c1) {
    for (std::size_t c = c0; c < c1; ++c) {
      std::uint32_t* h = hist_.data() + c * cells;
      for (std::size_t i = c * chunk_len; i < std::min(n, (c + 1) * chunk_len); ++i) ++h[key_[i]];
    }
  });
  // Cell totals, their prefix sum, then each chunk's starting slot per cell.
  parallel_for(cells, kCellGrain, [&](std::size_t b, std::size_t e) {
    for (std::size_t k = b; k < e; ++k) {
      std::uint32_t t = 0;
      for (std::size_t c = 0; c < chunks; ++c) t += hist_[c * cells + k];
      start_[k] = t;
    }
  });
  std::uint32_t run = 0;
  for (std::size_t k = 0; k < cells; ++k) {
    const std::uint32_t t = start_[k];
    start_[k] = run;
    run += t;
  }
  start_[cells] = run;
  parallel_for(cells, kCellGrain, [&](std::size_t b, std::size_t e) {
    for (std::size_t k = b; k < e; ++k) {
      std::uint32_t slot = start_[k];
      for (std::size_t c = 0; c < chunks; ++c) {
        const std::uint32_t t = hist_[c * cells + k];
        hist_[c * cells + k] = slot;
        slot += t;
      }
    }
  });
  parallel_for(chunks, 1, [&](std::size_t c0, std::size_t c1) {
    for (std::size_t c = c0; c < c1; ++c) {
      std::uint32_t* h = hist_.data() + c * cells;
      for (std::size_t i = c * chunk_len; i < std::min(n, (c + 1) * chunk_len); ++i)
        index_[h[key_[i]]++] = static_cast<std::uint32_t>(i);
    }
  });
}

std::size_t UniformGrid::bytes() const {
  return 4 * (start_.capacity() + index_.capacity() + key_.capacity() + hist_.capacity());
}

}  // namespace partix
