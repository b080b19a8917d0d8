#pragma once
/// \file
/// Uniform grid (cell list): particles sorted by cell with a parallel stable
/// counting sort, queried by scanning the 27 cells around a point.
///
/// Cells are numbered x fastest, so the three x-adjacent cells of each
/// (dy, dz) row are one contiguous run of the sorted index array: a query is
/// at most 9 runs (a few more where a periodic x axis wraps). Open axes
/// cover the bounding box of the points, recomputed at every build. When
/// that box would need more than max_cells cells (one particle 1e9 away from
/// the rest), the grid switches to hashed cells: each row (iy, iz) of cells
/// hashed to a bucket and its cells following it (ix consecutive), in n to 2n
/// buckets, so memory stays O(n) whatever the spread and the x cells of a
/// row stay one contiguous run; queries merge their buckets into runs, each
/// visited once, and the exact distance test discards the other cells that
/// share a bucket.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "partix/spatial/neighbor_types.hpp"

namespace partix {

class UniformGrid {
 public:
  enum class Mode : std::uint8_t { Dense, Hashed };

  /// Sorts p into cells of side >= cell_min (> 0). Wrapped axes of box tile
  /// the box exactly; max_cells 0 means the default cap, max(2n, 4096).
  void build(const PointsView& p, double cell_min, const PeriodicBox& box = {}, std::size_t max_cells = 0);

  /// Visits every j != i within r of particle i (r <= the build's cell_min),
  /// distances measured in p (the state asked for; the build's positions or
  /// ones moved by at most cell_min - r since).
  template <class F>
  void for_each_neighbor(const PointsView& p, std::size_t i, double r, F&& f) const {
    const double q[3] = {p(i, 0), p(i, 1), p(i, 2)};
    if (box_.any() && !interior(q))
      scan<true>(p, q, i, r * r, f);
    else
      scan<false>(p, q, i, r * r, f);
  }

  /// Particle indices in cell order (the permutation that reorders a store).
  std::span<const std::uint32_t> order() const { return index_; }
  /// Dense mode: cell c = ix + nx (iy + ny iz) holds the entries of
  /// order() from starts[c] up to, not including, starts[c + 1]. For
  /// kernels that batch the work of a whole cell.
  std::span<const std::uint32_t> cell_starts() const { return start_; }
  const PeriodicBox& box() const { return box_; }
  Mode mode() const { return mode_; }
  std::string_view mode_name() const { return mode_ == Mode::Dense ? "dense cells" : "hashed cells"; }
  /// Dense: cells; hashed: buckets.
  std::size_t cell_count() const { return start_.empty() ? 0 : start_.size() - 1; }
  std::array<std::int64_t, 3> dims() const { return dims_; }
  double cell_side(int c) const { return side_[c]; }
  std::size_t size() const { return index_.size(); }
  /// Bytes held (sorted indices, keys, cell starts, sort histograms).
  std::size_t bytes() const;

 private:
  std::int64_t coord(double x, int c) const;
  /// A query whose 27 cells touch no periodic face: every raw displacement
  /// is under two cell sides, below half the box when the axis has 5 cells
  /// or more, so the minimum image is the raw displacement itself (exactly:
  /// d - L * 0). Such queries skip the image arithmetic.
  bool interior(const double q[3]) const {
    if (mode_ != Mode::Dense) return false;
    for (int c = 0; c < 3; ++c) {
      if (!box_.wrap[static_cast<std::size_t>(c)]) continue;
      const std::int64_t k = coord(q[c], c);
      if (dims_[static_cast<std::size_t>(c)] < 5 || k < 1 || k > dims_[static_cast<std::size_t>(c)] - 2) return false;
    }
    return true;
  }
  std::uint32_t key(std::int64_t ix, std::int64_t iy, std::int64_t iz) const;
  /// Cells of one axis around cell c: up to 3, each once.
  int axis_cells(int axis, std::int64_t c, std::int64_t out[3]) const;
  void counting_sort(const PointsView& p);

  /// Two passes over each batch of a run: displacements and squared
  /// distances first (a branch-free loop the compiler vectorises), then the
  /// visitor for the hits. About one candidate in six is a neighbour, so
  /// keeping that unpredictable branch out of the arithmetic pays for the
  /// small buffers. A batch whose indices form one contiguous range (a store
  /// in cell order, as reordering keeps it) is read with plain loads instead
  /// of gathers, visiting the same set of j in index order.
  template <bool Wrap, class F>
  void visit_range(const PointsView& p, const double q[3], std::size_t skip, double r2, std::uint32_t b,
                   std::uint32_t e, F& f) const {
    constexpr std::uint32_t kBatch = 32;
    alignas(64) double bx[kBatch], by[kBatch], bz[kBatch], bd[kBatch];
    alignas(64) std::uint32_t bj[kBatch];
    const double* px = p.x;
    const double* py = p.x + p.stride;
    const double* pz = p.x + 2 * p.stride;
    for (std::uint32_t k0 = b; k0 < e; k0 += kBatch) {
      const std::uint32_t m = std::min(kBatch, e - k0);
      const std::uint32_t* idx = index_.data() + k0;
      std::uint32_t lo = idx[0], hi = idx[0];
      for (std::uint32_t t = 1; t < m; ++t) {
        lo = std::min(lo, idx[t]);
        hi = std::max(hi, idx[t]);
      }
      /// Distinct indices spanning exactly m values are the range [lo, hi].
      if (hi - lo == m - 1)
        distances<Wrap>(
            px + lo, py + lo, pz + lo, lo, q, m, [](std::uint32_t t) { return t; }, bj, bx, by, bz, bd);
      else
        distances<Wrap>(
            px, py, pz, 0, q, m, [idx](std::uint32_t t) { return idx[t]; }, bj, bx, by, bz, bd);
      for (std::uint32_t t = 0; t < m; ++t)
        if (bd[t] <= r2 && bj[t] != skip) f(bj[t], bx[t], by[t], bz[t], bd[t]);
    }
  }

  /// Candidate t is particle base + at(t), read at px[at(t)] (px offset by base).
  template <bool Wrap, class At>
  void distances(const double* px, const double* py, const double* pz, std::uint32_t base, const double q[3],
                 std::uint32_t m, At at, std::uint32_t* bj, double* bx, double* by, double* bz, double* bd) const {
    /// Locals, so the compiler knows the buffer stores cannot change them.
    const double qx = q[0], qy = q[1], qz = q[2];
    const double lx = box_len_[0], ly = box_len_[1], lz = box_len_[2];
    const double ix = inv_len_[0], iy = inv_len_[1], iz = inv_len_[2];
    for (std::uint32_t t = 0; t < m; ++t) {
      const std::uint32_t o = at(t);
      double dx = px[o] - qx, dy = py[o] - qy, dz = pz[o] - qz;
      if constexpr (Wrap) {
        /// Multiplying by 0 on open axes keeps this loop branch-free.
        dx -= lx * std::nearbyint(dx * ix);
        dy -= ly * std::nearbyint(dy * iy);
        dz -= lz * std::nearbyint(dz * iz);
      }
      bj[t] = base + o;
      bx[t] = dx;
      by[t] = dy;
      bz[t] = dz;
      bd[t] = (dx * dx + dy * dy) + dz * dz;
    }
  }

  template <bool Wrap, class F>
  void scan(const PointsView& p, const double q[3], std::size_t skip, double r2, F& f) const {
    if (index_.empty()) return;
    const std::int64_t c[3] = {coord(q[0], 0), coord(q[1], 1), coord(q[2], 2)};
    std::int64_t ys[3], zs[3], xs[3];
    const int ny = axis_cells(1, c[1], ys), nz = axis_cells(2, c[2], zs);
    if (mode_ == Mode::Hashed) {
      /// Each row (iy, iz) hashes to a random bucket and its x cells follow
      /// it, so after sorting the (up to 27) buckets the consecutive ones
      /// merge into contiguous runs, each visited once.
      const int nx = axis_cells(0, c[0], xs);
      std::uint32_t h[27];
      int m = 0;
      for (int a = 0; a < nz; ++a)
        for (int b = 0; b < ny; ++b)
          for (int d = 0; d < nx; ++d) h[m++] = key(xs[d], ys[b], zs[a]);
      std::sort(h, h + m);
      for (int a = 0; a < m;) {
        int e = a;
        while (e + 1 < m && h[e + 1] <= h[e] + 1) ++e;
        visit_range<Wrap>(p, q, skip, r2, start_[h[a]], start_[h[e] + 1], f);
        a = e + 1;
      }
      return;
    }
    /// Dense: the x cells of a row as contiguous runs [x0, x1].
    std::int64_t runs[2][2];
    int nruns = 1;
    const std::int64_t nxc = dims_[0], cx = c[0];
    if (box_.wrap[0] && nxc >= 3 && (cx == 0 || cx == nxc - 1)) {
      nruns = 2;
      runs[0][0] = cx == 0 ? nxc - 1 : nxc - 2;
      runs[0][1] = nxc - 1;
      runs[1][0] = 0;
      runs[1][1] = cx == 0 ? 1 : 0;
    } else if (box_.wrap[0] && nxc < 3) {
      runs[0][0] = 0;
      runs[0][1] = nxc - 1;
    } else {
      runs[0][0] = cx > 0 ? cx - 1 : 0;
      runs[0][1] = cx + 1 < nxc ? cx + 1 : nxc - 1;
    }
    for (int a = 0; a < nz; ++a)
      for (int b = 0; b < ny; ++b) {
        const std::int64_t row = nxc * (ys[b] + dims_[1] * zs[a]);
        for (int s = 0; s < nruns; ++s)
          visit_range<Wrap>(p, q, skip, r2, start_[static_cast<std::size_t>(row + runs[s][0])],
                            start_[static_cast<std::size_t>(row + runs[s][1] + 1)], f);
      }
  }

  Mode mode_ = Mode::Dense;
  PeriodicBox box_{};
  std::array<double, 3> lo_{};    ///< origin of cell 0 on each axis
  std::array<double, 3> side_{};  ///< cell side, >= the build's cell_min
  std::array<double, 3> inv_side_{};
  std::array<std::int64_t, 3> dims_{};  ///< cells per axis (dense; wrapped axes in both modes)
  std::array<double, 3> box_len_{};
  std::array<double, 3> inv_len_{};
  std::uint32_t hash_mask_ = 0;
  std::vector<std::uint32_t> start_{};  ///< first sorted slot of each cell, plus the end
  std::vector<std::uint32_t> index_{};  ///< particle indices in cell order
  std::vector<std::uint32_t> key_{};    ///< cell (bucket) of each particle, scratch of the sort
  std::vector<std::uint32_t> hist_{};   ///< per-chunk cell counts, scratch of the sort
};

}  // namespace partix
