// Extraction of locally essential trees (include/partix/forces/gravity_let.hpp).
#include "partix/forces/gravity_let.hpp"

#include <algorithm>

#include "../spatial/tree_walk.hpp"
#include "partix/spatial/octree.hpp"

namespace partix {

std::vector<TargetBox> let_target_boxes(const Octree& t, std::size_t group_size, std::size_t max_boxes) {
  std::vector<TargetBox> out;
  if (t.size() == 0) return out;
  const std::size_t size = std::max(group_size, (t.size() + max_boxes - 1) / std::max<std::size_t>(1, max_boxes));
  for (const std::uint32_t k : detail::find_groups(t, static_cast<std::uint32_t>(size))) {
    const OctreeNode& n = t.nodes()[k];
    TargetBox b;
    for (int d = 0; d < 3; ++d) b.lo[d] = n.lo[d], b.hi[d] = n.hi[d];
    out.push_back(b);
  }
  return out;
}

LetTree extract_let(const Octree& t, std::span<const TargetBox> boxes) {
  LetTree out;
  if (t.size() == 0 || boxes.empty()) return out;
  const auto& cells = t.cells();
  // Accepted by every box: then by every group inside one (a group's box
  // lies inside its target box, so its distance is no smaller).
  auto accepted_by_all = [&](std::uint32_t k) {
    for (const TargetBox& b : boxes)
      if (!(detail::box_dist2(cells[k].com, b.lo, b.hi) > cells[k].open2)) return false;
    return true;
  };
  auto emit = [&](std::uint32_t k) {
    LetNode n;
    for (int d = 0; d < 3; ++d) n.com[d] = cells[k].com[d];
    n.open2 = cells[k].open2;
    n.mass = t.moments()[k].mass;
    std::copy(t.moments()[k].quad, t.moments()[k].quad + 6, n.quad);
    n.begin = n.end = static_cast<std::uint32_t>(out.points.size());
    out.nodes.push_back(n);
    return static_cast<std::uint32_t>(out.nodes.size() - 1);
  };
  // Depth-first over the source tree: children of an internal node k are
  // k + 1, then each child's skip, up to k's own.
  auto visit = [&](auto&& self, std::uint32_t k) -> void {
    const std::uint32_t at = emit(k);
    const std::uint32_t skip = t.skips()[k];
    if (!accepted_by_all(k)) {
      if (skip == k + 1) {  // an opened leaf: its particles
        const OctreeNode& node = t.nodes()[k];
        for (std::uint32_t i = node.begin; i < node.end; ++i)
          out.points.push_back({t.sx()[i], t.sy()[i], t.sz()[i], t.mass(i)});
        out.nodes[at].end = static_cast<std::uint32_t>(out.points.size());
      } else {
        for (std::uint32_t c = k + 1; c < skip; c = t.skips()[c]) self(self, c);
      }
    }
    out.nodes[at].next = static_cast<std::uint32_t>(out.nodes.size());
  };
  visit(visit, 0);
  return out;
}

}  // namespace partix
