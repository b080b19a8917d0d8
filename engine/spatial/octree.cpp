#include "partix/spatial/octree.hpp"

#include <oneapi/tbb/parallel_sort.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "morton.hpp"
#include "partix/core/parallel.hpp"

namespace partix {
namespace {

constexpr int kBits = detail::kMortonBits;  // per dimension: 63-bit keys
constexpr std::uint64_t kCells = detail::kMortonCells;

struct Box {
  double lo[3], hi[3];
};

// min/max are exact and order-free, so any reduction order gives the same box.
Box bounding_box(const double* x, const double* y, const double* z, std::size_t n) {
  const std::size_t blocks = (n + kReduceBlock - 1) / kReduceBlock;
  std::vector<Box> part(blocks);
  const double* c[3] = {x, y, z};
  parallel_for(blocks, 1, [&](std::size_t b0, std::size_t b1) {
    for (std::size_t b = b0; b < b1; ++b) {
      Box bx;
      for (int d = 0; d < 3; ++d) bx.lo[d] = std::numeric_limits<double>::infinity(), bx.hi[d] = -bx.lo[d];
      for (std::size_t i = b * kReduceBlock; i < std::min(n, (b + 1) * kReduceBlock); ++i)
        for (int d = 0; d < 3; ++d) bx.lo[d] = std::min(bx.lo[d], c[d][i]), bx.hi[d] = std::max(bx.hi[d], c[d][i]);
      part[b] = bx;
    }
  });
  Box out = part[0];
  for (const Box& b : part)
    for (int d = 0; d < 3; ++d) out.lo[d] = std::min(out.lo[d], b.lo[d]), out.hi[d] = std::max(out.hi[d], b.hi[d]);
  return out;
}

}  // namespace

void Octree::compute_keys(const double* x, const double* y, const double* z, std::size_t n, const OctreeFrame* frame) {
  Box box{};
  double side = 0.0;
  if (frame) {
    for (int d = 0; d < 3; ++d) box.lo[d] = frame->lo[d];
    side = frame->side;
  } else {
    box = bounding_box(x, y, z, n);
    for (int d = 0; d < 3; ++d) side = std::max(side, box.hi[d] - box.lo[d]);
  }
  // A cube (not the box) keeps cells cubic; the factor keeps the far face
  // inside the last cell.
  const double scale = side > 0.0 ? (static_cast<double>(kCells) * (1.0 - 1e-12)) / side : 0.0;
  keys_.resize(n);
  const double* c[3] = {x, y, z};
  parallel_for(n, kElementGrain, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      std::uint64_t key = 0;
      for (int d = 0; d < 3; ++d) {
        // Clamped on both sides: a frame need not hold every particle.
        const auto cell =
            static_cast<std::uint64_t>(std::max(0.0, std::min((c[d][i] - box.lo[d]) * scale, double(kCells - 1))));
        key |= detail::morton_spread(cell) << (2 - d);
      }
      keys_[i] = {key, static_cast<std::uint32_t>(i)};
    }
  });
  oneapi::tbb::parallel_sort(keys_.begin(), keys_.end());
}

void Octree::build(const double* x, const double* y, const double* z, const double* m, double uniform_mass,
                   std::size_t n, const Params& p) {
  nodes_.clear();
  cells_.clear();
  moments_.clear();
  skips_.clear();
  leaves_.clear();
  if (n == 0) {
    keys_.clear(), sx_.clear(), sy_.clear(), sz_.clear(), sm_.clear();
    return;
  }
  compute_keys(x, y, z, n, p.frame);
  sx_.resize(n), sy_.resize(n), sz_.resize(n);
  // Equal masses are one scalar here as in the store: 8 B/particle less.
  if (m)
    sm_.resize(n);
  else
    sm_.clear(), sm_.shrink_to_fit();
  uniform_mass_ = uniform_mass;
  parallel_for(n, kElementGrain, [&](std::size_t b, std::size_t e) {
    for (std::size_t k = b; k < e; ++k) {
      const std::uint32_t i = keys_[k].index;
      sx_[k] = x[i], sy_[k] = y[i], sz_[k] = z[i];
      if (m) sm_[k] = m[i];
    }
  });
  build_topology(p);
  compute_moments(p);
}

bool Octree::built_from(const double* x, const double* y, const double* z, std::size_t n) const {
  if (n != keys_.size()) return false;
  // Exact comparison: the tree is reusable only for the very same state.
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint32_t i = keys_[k].index;
    if (x[i] != sx_[k] || y[i] != sy_[k] || z[i] != sz_[k]) return false;
  }
  return true;
}

void Octree::build_topology(const Params& p) {
  // Depth-first: a node, then its children's subtrees in octant order. A
  // cell whose particles all fall in one octant is not given a node of its
  // own (no single-child chains). At the deepest level the keys cannot
  // split further, so the node becomes a leaf whatever its size.
  const auto leaf_size = static_cast<std::uint32_t>(std::max(1, p.leaf_size));
  struct Frame {
    std::uint32_t begin, end;
    int level;
  };
  auto recurse = [&](auto&& self, Frame f) -> void {
    // Skip levels where every particle shares the octant.
    while (f.level < kBits && f.end - f.begin > leaf_size) {
      const int shift = 3 * (kBits - 1 - f.level);
      if ((keys_[f.begin].key >> shift & 7) != (keys_[f.end - 1].key >> shift & 7)) break;
      ++f.level;
    }
    const auto self_index = static_cast<std::uint32_t>(nodes_.size());
    nodes_.emplace_back();
    nodes_[self_index].begin = f.begin;
    nodes_[self_index].end = f.end;
    if (f.end - f.begin <= leaf_size || f.level >= kBits) {
      nodes_[self_index].leaf = true;
      nodes_[self_index].next = self_index + 1;
      leaves_.push_back(self_index);
      return;
    }
    const int shift = 3 * (kBits - 1 - f.level);
    std::uint32_t b = f.begin;
    for (std::uint64_t oct = 0; oct < 8 && b < f.end; ++oct) {
      const auto it = std::partition_point(keys_.begin() + b, keys_.begin() + f.end,
                                           [&](const KeyIndex& k) { return (k.key >> shift & 7) <= oct; });
      const auto e = static_cast<std::uint32_t>(it - keys_.begin());
      if (e > b) self(self, Frame{b, e, f.level + 1});
      b = e;
    }
    nodes_[self_index].next = static_cast<std::uint32_t>(nodes_.size());
  };
  recurse(recurse, Frame{0, static_cast<std::uint32_t>(keys_.size()), 0});
}

namespace {

// The centre of mass sum m x / sum m, held inside the node's tight box. In
// exact arithmetic it is inside; in floating point (m x) / m can land an
// ulp outside, and then a one-particle leaf (l = 0, opening radius 0)
// looks "outside" the group holding that very particle, is accepted as a
// cell, and the particle attracts itself across 1e-16: an acceleration of
// 1e29 at zero softening (issue 12).
void set_com(OctreeCell& cell, const OctreeNode& nd, double m, const double* c) {
  for (int d = 0; d < 3; ++d)
    cell.com[d] = m > 0 ? std::min(std::max(c[d] / m, nd.lo[d]), nd.hi[d])  // lo > hi with NaN: no UB
                        : 0.5 * (nd.lo[d] + nd.hi[d]);
}

void set_open2(OctreeCell& cell, const OctreeNode& nd, double theta) {
  double l = 0.0, delta2 = 0.0;
  for (int d = 0; d < 3; ++d) {
    l = std::max(l, nd.hi[d] - nd.lo[d]);
    const double off = cell.com[d] - 0.5 * (nd.lo[d] + nd.hi[d]);
    delta2 += off * off;
  }
  const double r = theta > 0.0 ? l / theta + std::sqrt(delta2) : std::numeric_limits<double>::infinity();
  cell.open2 = r * r;
}

// Adds mass m at offset d from the node's centre of mass to its quadrupole.
void add_quad(double* q, double m, const double* d) {
  const double r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
  q[0] += m * (3 * d[0] * d[0] - r2);
  q[1] += m * 3 * d[0] * d[1];
  q[2] += m * 3 * d[0] * d[2];
  q[3] += m * (3 * d[1] * d[1] - r2);
  q[4] += m * 3 * d[1] * d[2];
  q[5] += m * (3 * d[2] * d[2] - r2);
}

}  // namespace

void Octree::compute_moments(const Params& p) {
  // Leaves from particles (in parallel), then internal nodes from their
  // children, deepest first: in depth-first order every child has a larger
  // index than its parent, so a reverse sweep sees children done.
  cells_.assign(nodes_.size(), OctreeCell{});
  moments_.assign(nodes_.size(), OctreeMoments{});
  skips_.resize(nodes_.size());
  for (std::size_t k = 0; k < nodes_.size(); ++k) skips_[k] = nodes_[k].next;
  parallel_for(leaves_.size(), 16, [&](std::size_t b, std::size_t e) {
    for (std::size_t k = b; k < e; ++k) {
      const std::uint32_t n = leaves_[k];
      OctreeNode& nd = nodes_[n];
      OctreeCell& cell = cells_[n];
      OctreeMoments& mo = moments_[n];
      for (int d = 0; d < 3; ++d) nd.lo[d] = std::numeric_limits<double>::infinity(), nd.hi[d] = -nd.lo[d];
      double m = 0, c[3] = {0, 0, 0};
      const double* s[3] = {sx_.data(), sy_.data(), sz_.data()};
      for (std::uint32_t i = nd.begin; i < nd.end; ++i) {
        const double mi = mass(i);
        m += mi;
        for (int d = 0; d < 3; ++d) {
          c[d] += mi * s[d][i];
          nd.lo[d] = std::min(nd.lo[d], s[d][i]);
          nd.hi[d] = std::max(nd.hi[d], s[d][i]);
        }
      }
      mo.mass = m;
      set_com(cell, nd, m, c);
      if (m > 0)
        for (std::uint32_t i = nd.begin; i < nd.end; ++i) {
          const double off[3] = {s[0][i] - cell.com[0], s[1][i] - cell.com[1], s[2][i] - cell.com[2]};
          add_quad(mo.quad, mass(i), off);
        }
      set_open2(cell, nd, p.theta);
    }
  });
  for (std::size_t k = nodes_.size(); k-- > 0;) {
    OctreeNode& nd = nodes_[k];
    if (nd.leaf) continue;
    OctreeCell& cell = cells_[k];
    OctreeMoments& mo = moments_[k];
    for (int d = 0; d < 3; ++d) nd.lo[d] = std::numeric_limits<double>::infinity(), nd.hi[d] = -nd.lo[d];
    double m = 0, c[3] = {0, 0, 0};
    for (std::uint32_t ch = static_cast<std::uint32_t>(k) + 1; ch < nd.next; ch = nodes_[ch].next) {
      const OctreeNode& cn = nodes_[ch];
      const double cm = moments_[ch].mass;
      m += cm;
      for (int d = 0; d < 3; ++d) {
        c[d] += cm * cells_[ch].com[d];
        nd.lo[d] = std::min(nd.lo[d], cn.lo[d]);
        nd.hi[d] = std::max(nd.hi[d], cn.hi[d]);
      }
    }
    mo.mass = m;
    set_com(cell, nd, m, c);
    if (m > 0)
      for (std::uint32_t ch = static_cast<std::uint32_t>(k) + 1; ch < nd.next; ch = nodes_[ch].next) {
        // Parallel-axis theorem: the child's own quadrupole plus its mass
        // displaced to its centre.
        for (int j = 0; j < 6; ++j) mo.quad[j] += moments_[ch].quad[j];
        const double* cc = cells_[ch].com;
        const double off[3] = {cc[0] - cell.com[0], cc[1] - cell.com[1], cc[2] - cell.com[2]};
        add_quad(mo.quad, moments_[ch].mass, off);
      }
    set_open2(cell, nd, p.theta);
  }
}

std::size_t Octree::bytes() const {
  return keys_.capacity() * sizeof(KeyIndex) +
         (sx_.capacity() + sy_.capacity() + sz_.capacity() + sm_.capacity()) * sizeof(double) +
         nodes_.capacity() * sizeof(OctreeNode) + cells_.capacity() * sizeof(OctreeCell) +
         moments_.capacity() * sizeof(OctreeMoments) + (skips_.capacity() + leaves_.capacity()) * sizeof(std::uint32_t);
}

}  // namespace partix
