#pragma once
/// \file
/// Locally essential trees: what one process's Barnes-Hut walk needs of
/// another process's octree (Salmon & Warren 1994; GADGET's import of
/// remote nodes). The owner of a tree walks it against the target
/// domain's boxes and keeps every node some box opens, with its children;
/// a node every box accepts travels as a childless cell, an opened leaf
/// with its particles. A group of targets inside one of the boxes then
/// walks the pruned tree to exactly the interaction list it would get from
/// the whole one. Plain data, no MPI: engine/mpi moves it between ranks.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace partix {

class Octree;

/// One node of a pruned tree, in the source tree's depth-first order.
struct LetNode {
  double com[3] = {0.0, 0.0, 0.0};
  double open2 = 0.0;  ///< the source tree's squared opening radius
  double mass = 0.0;
  double quad[6] = {0, 0, 0, 0, 0, 0};  ///< traceless quadrupole about com (OctreeMoments::quad)
  std::uint32_t next = 0;               ///< index after this node's subtree (k + 1: no children here)
  std::uint32_t begin = 0, end = 0;     ///< its particles in LetTree::points (empty for a cell sent whole)
  std::uint32_t pad = 0;                ///< explicit, so no byte of a node sent between processes is undefined
};
static_assert(sizeof(LetNode) == 11 * sizeof(double) + 4 * sizeof(std::uint32_t));

struct LetPoint {
  double x = 0.0, y = 0.0, z = 0.0, m = 0.0;
};
static_assert(sizeof(LetPoint) == 4 * sizeof(double));

struct LetTree {
  std::vector<LetNode> nodes;
  std::vector<LetPoint> points;
  std::size_t bytes() const { return nodes.size() * sizeof(LetNode) + points.size() * sizeof(LetPoint); }
};

/// An axis-aligned box of target particles.
struct TargetBox {
  double lo[3] = {0.0, 0.0, 0.0};
  double hi[3] = {0.0, 0.0, 0.0};
};
static_assert(sizeof(TargetBox) == 6 * sizeof(double));

/// Tight boxes covering a tree's particles: its largest nodes of at most
/// max(group_size, size / max_boxes) particles, so every walk group of
/// that group size lies inside one of them.
std::vector<TargetBox> let_target_boxes(const Octree& t, std::size_t group_size, std::size_t max_boxes);

/// The part of t that groups inside `boxes` open (the tree's own opening
/// radii: Octree::Params::theta). Empty for an empty tree or no boxes.
LetTree extract_let(const Octree& t, std::span<const TargetBox> boxes);

}  // namespace partix
