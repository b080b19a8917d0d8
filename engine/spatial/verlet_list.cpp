#include "partix/spatial/verlet_list.hpp"

#include <cmath>

#include "moved.hpp"
#include "partix/core/parallel.hpp"

namespace partix {
namespace {

// A query visits ~100 candidates (~0.5 us): 512 of them per task.
constexpr std::size_t kListGrain = 512;

}  // namespace

void VerletList::build(const UniformGrid& grid, const PointsView& p, double r, double skin, const PeriodicBox& box) {
  const std::size_t n = p.n;
  const double reach = r + skin;
  skin_ = skin;
  box_ = box;
  offset_.assign(n + 1, 0);
  // Two passes (count, then fill) so each particle writes only its own
  // slots: no locks, and the same list for any thread count.
  parallel_for(n, kListGrain, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      std::size_t c = 0;
      grid.for_each_neighbor(p, i, reach, [&](std::uint32_t, double, double, double, double) { ++c; });
      offset_[i + 1] = c;
    }
  });
  for (std::size_t i = 0; i < n; ++i) offset_[i + 1] += offset_[i];
  list_.resize(offset_[n]);
  parallel_for(n, kListGrain, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      std::size_t k = offset_[i];
      grid.for_each_neighbor(p, i, reach, [&](std::uint32_t j, double, double, double, double) { list_[k++] = j; });
    }
  });
  detail::save_positions(p, x0_);
}

bool VerletList::stale(const PointsView& p) const {
  return p.n != size() || detail::moved_beyond(p, x0_, 0.5 * skin_, box_);
}

}  // namespace partix
