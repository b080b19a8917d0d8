#pragma once
/// \file
/// Barnes-Hut octree over Morton keys.
///
/// Build: bounding box -> 63-bit Morton keys (21 bits a dimension) -> sort of
/// (key, index) pairs (a total order, so the tree is the same for any thread
/// count) -> copies of positions and masses in key order (the walk reads
/// neighbours from adjacent memory) -> topology from the sorted keys, nodes
/// in one array in depth-first order with a skip index, so a walk needs no
/// stack -> moments bottom-up (monopole, traceless quadrupole) with each
/// node's tight bounding box. A node's fields live in three arrays, split
/// by who reads them (OctreeNode, OctreeCell, OctreeMoments).
#include <cstddef>
#include <cstdint>
#include <vector>

namespace partix {

/// A node's topology and tight box: what the tree's structure and the
/// group criteria read.
struct OctreeNode {
  double lo[3] = {0, 0, 0};  ///< tight bounding box of the node's particles
  double hi[3] = {0, 0, 0};
  std::uint32_t begin = 0, end = 0;  ///< particle range in key order
  std::uint32_t next = 0;            ///< index of the node after this subtree (k + 1 for a leaf)
  bool leaf = false;
};

/// What a walk reads at every node it visits, 32 bytes (two to a cache
/// line, in the walk's depth-first order): the centre of mass and the
/// squared opening radius. Kept apart from the boxes and moments, which a
/// walk reads only for the nodes it opens or accepts: at N = 1e6 the
/// 152-byte nodes this replaced cost three cache lines a visit, and the
/// walk was most of a force evaluation.
struct OctreeCell {
  double com[3] = {0.0, 0.0, 0.0};  ///< centre of mass
  double open2 = 0.0;               ///< (l / theta + delta)^2: accepted beyond this squared distance
};

/// Monopole and traceless quadrupole about the centre of mass.
struct OctreeMoments {
  double mass = 0.0;
  double quad[6] = {0, 0, 0, 0, 0, 0};  ///< sum m (3 d d^T - d^2 I) about com: xx, xy, xz, yy, yz, zz
};

/// A cube the keys are taken in instead of the particles' own bounding
/// cube: MPI ranks share one, so that each rank's tree has the cells of one
/// global tree (only cells a domain boundary cuts differ). Particles
/// outside it fall into its boundary cells: the tree stays correct (the
/// opening radii come from the nodes' tight boxes).
struct OctreeFrame {
  double lo[3] = {0.0, 0.0, 0.0};
  double side = 0.0;
};

class Octree {
 public:
  struct Params {
    int leaf_size = 16;
    double theta = 0.5;
    const OctreeFrame* frame = nullptr;  ///< null: the particles' own bounding cube
  };
  /// x, y, z: coordinate arrays; m: masses or nullptr with uniform_mass.
  void build(const double* x, const double* y, const double* z, const double* m, double uniform_mass, std::size_t n,
             const Params& p);

  /// True when the tree was built from exactly these positions.
  bool built_from(const double* x, const double* y, const double* z, std::size_t n) const;

  const std::vector<OctreeNode>& nodes() const { return nodes_; }
  /// Centre of mass and opening radius of node k, in node order.
  const std::vector<OctreeCell>& cells() const { return cells_; }
  const std::vector<OctreeMoments>& moments() const { return moments_; }
  /// nodes()[k].next, alone: the walk's other read at every visit. k + 1
  /// exactly when node k is a leaf (an internal node has children after it).
  const std::vector<std::uint32_t>& skips() const { return skips_; }
  const std::vector<std::uint32_t>& leaves() const { return leaves_; }
  /// Particle k in key order is original particle index(k).
  std::uint32_t index(std::size_t k) const { return keys_[k].index; }
  const double* sx() const { return sx_.data(); }
  const double* sy() const { return sy_.data(); }
  const double* sz() const { return sz_.data(); }
  /// Masses in key order; null when every particle has uniform_mass().
  const double* sm() const { return sm_.empty() ? nullptr : sm_.data(); }
  double uniform_mass() const { return uniform_mass_; }
  double mass(std::size_t k) const { return sm_.empty() ? uniform_mass_ : sm_[k]; }
  std::size_t size() const { return keys_.size(); }
  std::size_t bytes() const;

 private:
  void compute_keys(const double* x, const double* y, const double* z, std::size_t n, const OctreeFrame* frame);
  void build_topology(const Params& p);
  void compute_moments(const Params& p);

  struct KeyIndex {
    std::uint64_t key;
    std::uint32_t index;
    bool operator<(const KeyIndex& o) const { return key != o.key ? key < o.key : index < o.index; }
  };
  /// Sorted (key, index) pairs: a total order, so the same tree for any
  /// thread count. Kept between builds: one allocation, reused.
  std::vector<KeyIndex> keys_;
  std::vector<double> sx_, sy_, sz_, sm_;
  double uniform_mass_ = 0.0;
  std::vector<OctreeNode> nodes_;
  std::vector<OctreeCell> cells_;
  std::vector<OctreeMoments> moments_;
  std::vector<std::uint32_t> skips_;
  std::vector<std::uint32_t> leaves_;
};

}  // namespace partix
