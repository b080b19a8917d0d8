// The neighbour-search part of the rebuild phase: which structure the
// kernels need, periodic wrapping, and the store's reordering into cell
// order (ARCHITECTURE.md, step 2).
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "partix/core/parallel.hpp"
#include "partix/spatial/neighbors.hpp"
#include "partix/system.hpp"

namespace partix {

void System::plan_neighbors() {
  NeighborNeeds merged;
  bool prefer_kdtree = false;
  std::string first;
  for (const auto& k : kernels_) {
    const KernelNeeds needs = k->needs();
    if (!needs.neighbors.active()) continue;
    // One structure serves every kernel, so they must agree on the world.
    if (!first.empty() && needs.neighbors.box != merged.box)
      throw std::invalid_argument("kernels '" + first + "' and '" + std::string(k->name()) +
                                  "' ask for neighbours in different periodic boxes");
    if (first.empty()) first = k->name();
    merged.radius = std::max(merged.radius, needs.neighbors.radius);
    merged.k = std::max(merged.k, needs.neighbors.k);
    merged.box = needs.neighbors.box;
    prefer_kdtree |= needs.spatial == Spatial::KdTree;
  }
  neighbors_ = merged.active() ? std::make_unique<Neighbors>(desc_.neighbors, merged, prefer_kdtree) : nullptr;
  neighbors_planned_ = true;
}

void System::wrap_periodic() {
  const PeriodicBox& box = neighbors_->needs().box;
  if (!box.any()) return;
  const std::size_t n = store_.size();
  for (int c = 0; c < 3; ++c) {
    if (!box.wrap[c]) continue;
    double* x = store_.component(Attr::Position, c);
    const double lo = box.lo[c], len = box.length(c);
    parallel_for(n, kElementGrain, [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i) {
        if (x[i] >= lo && x[i] < lo + len) continue;
        double w = x[i] - len * std::floor((x[i] - lo) / len);
        // Rounding can land a point a hair below lo on exactly lo + len.
        if (!(w < lo + len)) w = lo;
        x[i] = std::max(w, lo);
      }
    });
  }
}

void System::reorder_store() {
  ScopedTimer t(profile_, "reorder");
  const std::size_t n = store_.size();
  const std::vector<std::uint32_t> perm = neighbors_->cell_order(positions());
  store_.permute(perm);
  for (auto& k : kernels_) k->on_reindex(perm, n);
}

}  // namespace partix
