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
/// node's tight bounding box.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace partix {

struct OctreeNode {
  double com[3] = {0.0, 0.0, 0.0};  ///< centre of mass
  double mass = 0.0;
  double quad[6] = {0, 0, 0, 0, 0, 0};  ///< sum m (3 d d^T - d^2 I) about com: xx, xy, xz, yy, yz, zz
  double lo[3] = {0, 0, 0};             ///< tight bounding box of the node's particles
  double hi[3] = {0, 0, 0};
  double open2 = 0.0;                ///< (l / theta + delta)^2: accepted beyond this squared distance
  std::uint32_t begin = 0, end = 0;  ///< particle range in key order
  std::uint32_t next = 0;            ///< index of the node after this subtree
  bool leaf = false;
};

class Octree {
 public:
  struct Params {
    int leaf_size = 16;
    double theta = 0.5;
  };
  /// x, y, z: coordinate arrays; m: masses or nullptr with uniform_mass.
  void build(const double* x, const double* y, const double* z, const double* m, double uniform_mass, std::size_t n,
             const Params& p);

  /// True when the tree was built from exactly these positions.
  bool built_from(const double* x, const double* y, const double* z, std::size_t n) const;

  const std::vector<OctreeNode>& nodes() const { return nodes_; }
  const std::vector<std::uint32_t>& leaves() const { return leaves_; }
  /// Particle k in key order is original particle index(k).
  std::uint32_t index(std::size_t k) const { return keys_[k].index; }
  const double* sx() const { return sx_.data(); }
  const double* sy() const { return sy_.data(); }
  const double* sz() const { return sz_.data(); }
  const double* sm() const { return sm_.data(); }
  std::size_t size() const { return keys_.size(); }
  std::size_t bytes() const;

 private:
  void compute_keys(const double* x, const double* y, const double* z, std::size_t n);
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
  std::vector<OctreeNode> nodes_;
  std::vector<std::uint32_t> leaves_;
};

}  // namespace partix
