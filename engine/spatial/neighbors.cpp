#include "partix/spatial/neighbors.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "bounding_box.hpp"
#include "moved.hpp"

namespace partix {
namespace {

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

// Particles per cell of the grid used only to find a cell order for a
// k-d tree scene (no radius to size cells by): a few per cell keeps the
// order local without a cell array larger than the store.
constexpr double kOrderParticlesPerCell = 4.0;

}  // namespace

Neighbors::Neighbors(const NeighborDesc& desc, const NeighborNeeds& needs, bool prefer_kdtree)
    : desc_(desc), needs_(needs) {
  if (!needs.active()) throw std::invalid_argument("neighbour search built for kernels that need none");
  if (!(desc.skin >= 0.0)) throw std::invalid_argument("neighbour skin must be >= 0");
  const std::string k = std::to_string(needs.k), r = fmt("%g", needs.radius);
  switch (desc.method) {
    case NeighborMethod::Auto:
      if (needs.k > 0) {
        method_ = NeighborMethod::KdTree;
        reason_ = "auto: a kernel asks for its " + k + " nearest, which only the k-d tree answers";
      } else if (prefer_kdtree) {
        method_ = NeighborMethod::KdTree;
        reason_ = "auto: a kernel prefers the k-d tree";
      } else {
        method_ = NeighborMethod::Grid;
        reason_ = "auto: radius queries only (r = " + r + "), which the grid answers at O(1) cost per neighbour";
      }
      break;
    case NeighborMethod::Grid:
      if (needs.k > 0)
        throw std::invalid_argument("neighbors = \"grid\" cannot answer k-nearest queries (a kernel asks for k = " + k +
                                    "): use \"kdtree\" or \"auto\"");
      method_ = NeighborMethod::Grid;
      reason_ = "the scene asks for it (neighbors = \"grid\")";
      break;
    case NeighborMethod::KdTree:
      method_ = NeighborMethod::KdTree;
      reason_ = "the scene asks for it (neighbors = \"kdtree\")";
      break;
  }
  if (desc.verlet_list && !(desc.skin > 0.0))
    throw std::invalid_argument("a Verlet list needs a skin > 0 (neighbor_skin)");
  if (desc.verlet_list && method_ != NeighborMethod::Grid)
    throw std::invalid_argument("a Verlet list is built from the grid: it cannot serve k-d tree queries");
  if (method_ == NeighborMethod::KdTree) kdtree_ = std::make_unique<KdTree>();
}

bool Neighbors::stale(const PointsView& p) const {
  if (desc_.verlet_list) return verlet_.stale(p);
  // The grid is rebuilt every step: its sort costs less than one query
  // pass, and its bounding box follows the particles.
  if (method_ == NeighborMethod::Grid || desc_.skin == 0.0) return true;
  // k-d tree with a skin: reused while nobody has moved skin / 2, leaving
  // the other half for the integrator's stages within the step.
  return detail::moved_beyond(p, x0_, 0.5 * desc_.skin, needs_.box);
}

void Neighbors::build(const PointsView& p) {
  if (method_ == NeighborMethod::Grid) {
    grid_.build(p, reach(), needs_.box);
    if (desc_.verlet_list) verlet_.build(grid_, p, needs_.radius, desc_.skin, needs_.box);
  } else {
    kdtree_->build(p, needs_.box, desc_.skin);
    if (desc_.skin > 0.0) detail::save_positions(p, x0_);
  }
  built_ = p;
  ++builds_;
}

std::vector<double> Neighbors::reference_positions() const {
  if (builds_ == 0) return {};
  if (desc_.verlet_list) return verlet_.reference();
  if (method_ == NeighborMethod::KdTree && desc_.skin > 0.0) return x0_;
  return {};
}

void Neighbors::restore(const PointsView& p, std::vector<double> x0) {
  if (x0.empty()) return;
  if (x0.size() != 3 * p.n) throw std::invalid_argument("Neighbors::restore: positions of another particle count");
  restored_ = std::move(x0);
  build(PointsView{restored_.data(), p.n, p.n});
  built_ = p;
}

bool Neighbors::update(const PointsView& p, bool force) {
  // Index-based structures survive the store swapping its position buffer
  // (each step commits into a fresh one); a resize or reorder needs a build
  // (reorders and removals force one).
  const bool moved_store = p.stride != built_.stride || p.n != built_.n;
  if (!force && !moved_store && builds_ > 0 && !stale(p)) return false;
  build(p);
  return true;
}

std::vector<std::uint32_t> Neighbors::cell_order(const PointsView& p) {
  if (method_ == NeighborMethod::Grid) {
    grid_.build(p, reach(), needs_.box);
    built_ = {};  // the structure proper (a Verlet list) is rebuilt after the permutation
    return {grid_.order().begin(), grid_.order().end()};
  }
  double side = needs_.radius + desc_.skin;
  if (side <= 0.0) {
    const Bounds b = bounding_box(p);
    double volume = 1.0, longest = 0.0;
    for (int c = 0; c < 3; ++c) {
      const double len = needs_.box.wrap[c] ? needs_.box.length(c) : b.hi[c] - b.lo[c];
      longest = std::max(longest, len);
      if (len > 0.0) volume *= len;
    }
    side = longest > 0.0 ? std::cbrt(volume * kOrderParticlesPerCell / static_cast<double>(p.n)) : 1.0;
  }
  UniformGrid g;
  g.build(p, side, needs_.box);
  return {g.order().begin(), g.order().end()};
}

double Neighbors::bytes_per_particle() const {
  if (built_.n == 0) return 0.0;
  std::size_t bytes = 8 * x0_.capacity();
  if (method_ == NeighborMethod::Grid) bytes += grid_.bytes();
  if (desc_.verlet_list) bytes += verlet_.bytes();
  if (kdtree_) bytes += kdtree_->bytes();
  return static_cast<double>(bytes) / static_cast<double>(built_.n);
}

std::string Neighbors::describe() const {
  std::string s(method_name(method_));
  if (method_ == NeighborMethod::Grid && builds_ > 0) {
    const auto d = grid_.dims();
    s += " (" + std::string(grid_.mode_name());
    if (grid_.mode() == UniformGrid::Mode::Dense)
      s += " " + std::to_string(d[0]) + "x" + std::to_string(d[1]) + "x" + std::to_string(d[2]);
    else
      s += ", " + std::to_string(grid_.cell_count()) +
           " buckets: the bounding box would need more cells than the cap of max(2n, 4096)";
    s += ", side >= " + fmt("%g", reach()) + ")";
  }
  if (desc_.verlet_list) s += " + Verlet list (skin " + fmt("%g", desc_.skin) + ")";
  s += ": " + reason_;
  if (needs_.box.any()) s += "; periodic box";
  s += "; " + fmt("%.1f", bytes_per_particle()) + " B/particle";
  return s;
}

}  // namespace partix
