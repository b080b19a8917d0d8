// Barnes-Hut force evaluation: one tree walk per leaf (a group of nearby
// targets sharing one interaction list), then vectorised sums of the list
// for every target of the group.
#include <oneapi/tbb/enumerable_thread_specific.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "../spatial/tree_walk.hpp"
#include "gravity_sums.hpp"
#include "partix/core/parallel.hpp"
#include "partix/forces/gravity.hpp"
#include "partix/forces/gravity_let.hpp"
#include "partix/spatial/octree.hpp"

namespace partix {
namespace {

// One group walk costs ~1e4-1e5 flops; 4 groups per task keep TBB's cost
// negligible while leaving thousands of tasks to balance at N = 1e5.
constexpr std::size_t kGroupGrain = 4;

// Interaction list of one group, structure of arrays so the sums vectorise.
// Grown geometrically and written through raw pointers: the walk appends
// thousands of entries per group, and push_back's checks on fourteen
// vectors cost as much as the sums themselves.
// Coordinates are stored relative to the group's centre (the origin):
// exact in double, and what keeps single precision accurate in the mixed
// mode (offsets, not coordinates near 1e3 or 1e12, are rounded).
template <class T>
class List {
 public:
  static constexpr int kPoint = 4, kCell = 10;
  void clear(const double* origin) {
    np_ = nc_ = 0;
    for (int d = 0; d < 3; ++d) o_[d] = origin[d];
  }
  void add_points(const Octree& t, std::uint32_t b, std::uint32_t e) {
    const std::size_t k = e - b;
    reserve(points_, cap_p_, np_ + k, kPoint);
    const double* src[3] = {t.sx(), t.sy(), t.sz()};
    for (int c = 0; c < 3; ++c) {
      T* dst = points_[c].data() + np_;
      for (std::uint32_t i = b; i < e; ++i) dst[i - b] = static_cast<T>(src[c][i] - o_[c]);
    }
    if (t.sm())
      std::transform(t.sm() + b, t.sm() + e, points_[3].data() + np_, [](double m) { return static_cast<T>(m); });
    else
      std::fill_n(points_[3].data() + np_, k, static_cast<T>(t.uniform_mass()));
    np_ += k;
  }
  // Another process's particles (a locally essential tree's opened leaf).
  void add_points(const LetPoint* p, std::size_t k) {
    reserve(points_, cap_p_, np_ + k, kPoint);
    for (std::size_t i = 0; i < k; ++i) {
      points_[0][np_ + i] = static_cast<T>(p[i].x - o_[0]);
      points_[1][np_ + i] = static_cast<T>(p[i].y - o_[1]);
      points_[2][np_ + i] = static_cast<T>(p[i].z - o_[2]);
      points_[3][np_ + i] = static_cast<T>(p[i].m);
    }
    np_ += k;
  }
  void add_cell(const double* com, double mass, const double* quad, bool quadrupole) {
    reserve(cells_, cap_c_, nc_ + 1, kCell);
    for (int d = 0; d < 3; ++d) cells_[d][nc_] = static_cast<T>(com[d] - o_[d]);
    cells_[3][nc_] = static_cast<T>(mass);
    for (int j = 0; j < 6; ++j) cells_[4 + j][nc_] = static_cast<T>(quadrupole ? quad[j] : 0.0);
    ++nc_;
  }
  std::size_t points() const { return np_; }
  std::size_t cells() const { return nc_; }
  const T* p(int c) const { return points_[c].data(); }
  detail::CellList<T> cell_list() const {
    return {cells_[0].data(),
            cells_[1].data(),
            cells_[2].data(),
            cells_[3].data(),
            cells_[4].data(),
            cells_[5].data(),
            cells_[6].data(),
            cells_[7].data(),
            cells_[8].data(),
            cells_[9].data(),
            nc_};
  }

 private:
  template <std::size_t K>
  static void reserve(std::array<std::vector<T>, K>& v, std::size_t& cap, std::size_t need, int) {
    if (need <= cap) return;
    cap = std::max<std::size_t>(need, 2 * cap + 256);
    for (auto& a : v) a.resize(cap);
  }
  std::array<std::vector<T>, kPoint> points_;
  std::array<std::vector<T>, kCell> cells_;
  double o_[3] = {0.0, 0.0, 0.0};
  std::size_t np_ = 0, nc_ = 0, cap_p_ = 0, cap_c_ = 0;
};

// Stackless walk with skip indices. A node is accepted when every target
// of the group (its bounding box) lies beyond l/theta + delta of the
// node's centre of mass; that radius also exceeds the node's extent around
// its centre of mass, so no accepted node can contain a target. Every
// visit reads a 32-byte cell and a skip index, both in walk order; boxes
// and moments only for the nodes opened as leaves or accepted.
template <class T>
void walk(const Octree& t, const OctreeNode& group, bool quadrupole, List<T>& L) {
  const OctreeCell* cells = t.cells().data();
  const std::uint32_t* skip = t.skips().data();
  const auto n = static_cast<std::uint32_t>(t.cells().size());
  for (std::uint32_t k = 0; k < n;) {
    if (detail::box_dist2(cells[k].com, group.lo, group.hi) > cells[k].open2) {
      L.add_cell(cells[k].com, t.moments()[k].mass, t.moments()[k].quad, quadrupole);
      k = skip[k];
    } else if (skip[k] == k + 1) {  // a leaf
      L.add_points(t, t.nodes()[k].begin, t.nodes()[k].end);
      ++k;
    } else {
      ++k;
    }
  }
}

// The same walk over another process's pruned tree: the group lies inside
// one of the boxes it was extracted for, so it meets the same nodes as in
// the whole tree, and a childless node is one every box accepted (taken
// as a cell should rounding ever say otherwise: its particles are not here).
template <class T>
void walk(const LetTree& t, const OctreeNode& group, bool quadrupole, List<T>& L) {
  const LetNode* nodes = t.nodes.data();
  const auto n = static_cast<std::uint32_t>(t.nodes.size());
  for (std::uint32_t k = 0; k < n;) {
    const LetNode& c = nodes[k];
    const bool far = detail::box_dist2(c.com, group.lo, group.hi) > c.open2;
    if (far || (c.next == k + 1 && c.begin == c.end)) {
      L.add_cell(c.com, c.mass, c.quad, quadrupole);
      k = c.next;
    } else {
      if (c.next == k + 1) L.add_points(t.points.data() + c.begin, c.end - c.begin);
      ++k;
    }
  }
}

// One walk per group, then the list summed for each of its targets. Every
// target belongs to exactly one group, so each acceleration slot is written
// by one task, in a fixed order.
// With active flags (block time steps) only the groups holding an active
// target walk, and only active targets are summed: the same list, so the
// same bits as in a full evaluation.
// Remote trees (other ranks' locally essential trees) extend each group's
// list after its own tree's entries; the per-particle work, when asked
// for, is the length of the list each target summed.
template <class T>
void walk_groups(const Octree& t, const std::vector<std::uint32_t>& groups, const GravityDesc& d, const ForceState& s,
                 double* a, double* phi, const std::uint8_t* active, std::span<const LetTree> remote,
                 double* particle_work, std::vector<double>& work) {
  const std::size_t stride = s.stride();
  const double eps2 = d.softening * d.softening, G = d.G;
  oneapi::tbb::enumerable_thread_specific<List<T>> lists;
  parallel_for(groups.size(), kGroupGrain, [&](std::size_t b, std::size_t e) {
    List<T>& L = lists.local();
    for (std::size_t g = b; g < e; ++g) {
      const OctreeNode& group = t.nodes()[groups[g]];
      std::uint32_t targets = group.end - group.begin;
      if (active) {
        targets = 0;
        for (std::uint32_t k = group.begin; k < group.end; ++k) targets += active[t.index(k)];
        if (targets == 0) continue;
      }
      const double origin[3] = {0.5 * (group.lo[0] + group.hi[0]), 0.5 * (group.lo[1] + group.hi[1]),
                                0.5 * (group.lo[2] + group.hi[2])};
      L.clear(origin);
      walk(t, group, d.quadrupole, L);
      for (const LetTree& r : remote) walk(r, group, d.quadrupole, L);
      const detail::CellList<T> cells = L.cell_list();
      const auto length = static_cast<double>(L.points() + L.cells());
      work[g] = static_cast<double>(targets) * length;
      for (std::uint32_t k = group.begin; k < group.end; ++k) {
        if (active && !active[t.index(k)]) continue;
        const T xi = static_cast<T>(t.sx()[k] - origin[0]), yi = static_cast<T>(t.sy()[k] - origin[1]),
                zi = static_cast<T>(t.sz()[k] - origin[2]);
        const detail::GravitySum pp =
            detail::sum_points(L.p(0), L.p(1), L.p(2), L.p(3), L.points(), xi, yi, zi, static_cast<T>(eps2));
        const detail::GravitySum pc = detail::sum_cells(cells, xi, yi, zi, static_cast<T>(eps2));
        const std::uint32_t i = t.index(k);
        if (particle_work) particle_work[i] = length;
        if (a)
          for (int c = 0; c < 3; ++c) a[c * stride + i] += G * (pp.a[c] + pc.a[c]);
        // The self pair (r = eps) is removed as in direct summation.
        if (phi) phi[i] = -G * (pp.phi + pc.phi - (eps2 > 0.0 ? t.mass(k) / std::sqrt(eps2) : 0.0));
      }
    }
  });
}

}  // namespace

void BarnesHutGravity::evaluate(const ForceState& s, double* a, double* phi, const std::uint8_t* active,
                                std::span<const LetTree> remote, double* particle_work) const {
  using clock = std::chrono::steady_clock;
  if (!s.octree) throw std::logic_error("gravity_barnes_hut: evaluated without the system's octree");
  const auto t1 = clock::now();
  const Octree& t = *s.octree;
  const std::vector<std::uint32_t> leaves = detail::find_groups(t, static_cast<std::uint32_t>(d_.group_size));
  std::vector<double> work(leaves.size());
  if (d_.precision == GravityPrecision::Mixed)
    walk_groups<float>(t, leaves, d_, s, a, phi, active, remote, particle_work, work);
  else
    walk_groups<double>(t, leaves, d_, s, a, phi, active, remote, particle_work, work);
  const auto t2 = clock::now();
  stats_.interactions = 0.0;
  for (double w : work) stats_.interactions += w;
  stats_.nodes = t.nodes().size();
  stats_.walk_s = std::chrono::duration<double>(t2 - t1).count();
}

void BarnesHutGravity::accumulate(const ForceState& s, double* a) const { evaluate(s, a, s.potential); }

void BarnesHutGravity::accumulate_with(const ForceState& s, double* a, double* phi, std::span<const LetTree> remote,
                                       double* particle_work) const {
  evaluate(s, a, phi, nullptr, remote, particle_work);
}

void BarnesHutGravity::accumulate_subset(const ForceState& s, double* a, std::span<const std::uint32_t> targets) const {
  std::vector<std::uint8_t> active(s.n(), 0);
  for (const std::uint32_t i : targets) active[i] = 1;
  evaluate(s, a, nullptr, active.data());
}

void BarnesHutGravity::potentials(const ForceState& s, double* phi) const {
  if (s.potential && s.potential_current) {
    std::copy(s.potential, s.potential + s.n(), phi);
    return;
  }
  evaluate(s, nullptr, phi);
}

// The state's potentials: the cache when current, else one walk, into the
// cache when there is one (the system then counts it current: a start's
// energy and its per-particle split take one walk, not two), else into own.
const double* BarnesHutGravity::current_potentials(const ForceState& s, std::vector<double>& own) const {
  if (s.potential && s.potential_current) return s.potential;
  double* phi = s.potential;
  if (!phi) {
    own.resize(s.n());
    phi = own.data();
  }
  evaluate(s, nullptr, phi);
  return phi;
}

bool BarnesHutGravity::particle_energies(const ForceState& s, double* e) const {
  std::vector<double> own;
  const double* phi = current_potentials(s, own);
  for (std::size_t i = 0; i < s.n(); ++i) e[i] += 0.5 * s.mass(i) * phi[i];
  return true;
}

double BarnesHutGravity::potential(const ForceState& s) const {
  std::vector<double> own;
  const double* phi = current_potentials(s, own);
  return 0.5 * deterministic_sum(s.n(), [&](std::size_t i) { return s.mass(i) * phi[i]; });
}

std::string gravity_precision();
std::string gravity_number(double v);

std::string BarnesHutGravity::describe() const {
  return "gravity_barnes_hut: octree (Morton keys), theta = " + gravity_number(d_.theta) +
         (d_.quadrupole ? ", quadrupole" : ", monopole") + ", leaf " + std::to_string(d_.leaf_size) + ", group " +
         std::to_string(d_.group_size) + ", eps = " + gravity_number(d_.softening) + ", " +
         (d_.precision == GravityPrecision::Mixed
              ? std::string(
                    "mixed precision (single-precision interactions on offsets from each group's centre, double sums)")
              : gravity_precision()) +
         "; walks the system's octree";
}

}  // namespace partix
