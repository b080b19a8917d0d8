// The boids rules batched per grid cell. Every agent of a cell has the same
// 27-cell candidate set, so the candidates are copied once per cell into
// contiguous arrays (periodic images shifted by whole box lengths) and each
// agent of the cell sums over them in one vectorised loop: no visitor call
// and no gather per candidate. Used for metric neighbours on a dense grid;
// other cases take the generic path through the neighbour interface.
#include <algorithm>
#include <cmath>
#include <vector>

#include "boids_rules.hpp"
#include "partix/core/parallel.hpp"
#include "partix/spatial/neighbors.hpp"

namespace partix::detail {
namespace {

// A cell's candidates, structure of arrays.
struct Candidates {
  std::vector<double> x, y, z, vx, vy, vz;
  std::size_t n = 0;
  void reserve(std::size_t k) {
    if (x.size() >= k) return;
    for (auto* v : {&x, &y, &z, &vx, &vy, &vz}) v->resize(std::max(k, 2 * v->size()));
  }
  CandidateView view() const { return {x.data(), y.data(), z.data(), vx.data(), vy.data(), vz.data(), n}; }
};

// Neighbouring cell indices of one axis with the image shift (in box
// lengths) a periodic wrap implies; false where the axis cannot be batched.
int axis_neighbours(std::int64_t c, std::int64_t dims, bool wrap, std::int64_t cell[3], int shift[3]) {
  int k = 0;
  for (int d = -1; d <= 1; ++d) {
    std::int64_t v = c + d;
    int s = 0;
    if (wrap) {
      if (v < 0) v += dims, s = -1;
      if (v >= dims) v -= dims, s = 1;
    } else if (v < 0 || v >= dims) {
      continue;
    }
    cell[k] = v, shift[k] = s, ++k;
  }
  return k;
}

}  // namespace

bool boids_by_cells(const BoidsDesc& d, const ForceState& s, double* a) {
  const Neighbors* nb = s.neighbors;
  if (!nb || d.topological > 0 || nb->verlet() || nb->method() != NeighborMethod::Grid) return false;
  const UniformGrid& g = nb->grid();
  if (g.mode() != UniformGrid::Mode::Dense || g.size() != s.n()) return false;
  const auto dims = g.dims();
  const PeriodicBox& box = g.box();
  // Fewer than 3 cells on a wrapped axis would list a cell twice.
  for (int c = 0; c < 3; ++c)
    if (box.wrap[static_cast<std::size_t>(c)] && dims[static_cast<std::size_t>(c)] < 3) return false;
  const auto starts = g.cell_starts();
  const auto order = g.order();
  const std::size_t st = s.stride();
  const double* x = s.x;
  const double* v = s.v;
  const double L[3] = {box.wrap[0] ? box.length(0) : 0.0, box.wrap[1] ? box.length(1) : 0.0,
                       box.wrap[2] ? box.length(2) : 0.0};
  const std::size_t ncells = static_cast<std::size_t>(dims[0] * dims[1] * dims[2]);
  const RuleParams rp = rule_params(d);
  // A few dozen agents per cell-task group keeps tasks near 20-50 us.
  parallel_for(ncells, 16, [&](std::size_t c0, std::size_t c1) {
    Candidates cand;
    for (std::size_t cell = c0; cell < c1; ++cell) {
      if (starts[cell] == starts[cell + 1]) continue;
      const auto ix = static_cast<std::int64_t>(cell % static_cast<std::size_t>(dims[0]));
      const auto iy =
          static_cast<std::int64_t>((cell / static_cast<std::size_t>(dims[0])) % static_cast<std::size_t>(dims[1]));
      const auto iz = static_cast<std::int64_t>(cell / static_cast<std::size_t>(dims[0] * dims[1]));
      std::int64_t cx[3], cy[3], cz[3];
      int sx[3], sy[3], sz[3];
      const int nx = axis_neighbours(ix, dims[0], box.wrap[0], cx, sx);
      const int ny = axis_neighbours(iy, dims[1], box.wrap[1], cy, sy);
      const int nz = axis_neighbours(iz, dims[2], box.wrap[2], cz, sz);
      cand.n = 0;
      for (int a3 = 0; a3 < nz; ++a3)
        for (int b3 = 0; b3 < ny; ++b3)
          for (int c3 = 0; c3 < nx; ++c3) {
            const auto other = static_cast<std::size_t>(cx[c3] + dims[0] * (cy[b3] + dims[1] * cz[a3]));
            const std::uint32_t b = starts[other], e = starts[other + 1];
            cand.reserve(cand.n + (e - b));
            const double ox = sx[c3] * L[0], oy = sy[b3] * L[1], oz = sz[a3] * L[2];
            for (std::uint32_t k = b; k < e; ++k) {
              const std::uint32_t j = order[k];
              cand.x[cand.n] = x[j] + ox, cand.y[cand.n] = x[st + j] + oy, cand.z[cand.n] = x[2 * st + j] + oz;
              cand.vx[cand.n] = v[j], cand.vy[cand.n] = v[st + j], cand.vz[cand.n] = v[2 * st + j];
              ++cand.n;
            }
          }
      for (std::uint32_t k = starts[cell]; k < starts[cell + 1]; ++k) {
        const std::uint32_t i = order[k];
        const double xi[3] = {x[i], x[st + i], x[2 * st + i]};
        const double vi[3] = {v[i], v[st + i], v[2 * st + i]};
        RuleSums m;
        sum_candidates<simd::Native<double>>(rp, xi, vi, cand.view(), m);
        double steer[3];
        finish_steering(d, xi, vi, m, steer);
        for (int c = 0; c < 3; ++c) a[c * st + i] += steer[c];
      }
    }
  });
  return true;
}

}  // namespace partix::detail
