// Barnes-Hut Coulomb forces over the system's octree. The octree's own
// moments are of mass; the charge moments (raw moments sum q d^n, n = 0..3,
// about each cell's geometric centre; the quadrupole is made traceless when
// a cell enters a list) are computed here at each evaluation, bottom-up,
// into buffers of the call: the kernel keeps no state. Then, as for gravity,
// one walk per group of targets and the resulting lists summed for each
// target.
#include <oneapi/tbb/enumerable_thread_specific.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "../spatial/tree_walk.hpp"
#include "coulomb_sums.hpp"
#include "partix/core/parallel.hpp"
#include "partix/forces/coulomb.hpp"
#include "partix/plugin/keys.hpp"
#include "partix/spatial/octree.hpp"

namespace partix {
namespace {

constexpr std::size_t kGroupGrain = 4;  // as for gravity: thousands of tasks at N = 1e5
constexpr std::size_t kLeafGrain = 16;

// Charge moments of every node about its centre, structure of arrays, in
// node order: raw moments sum q d^n (n = 0..3) of the offsets d, which
// shift from a child's centre to its parent's by the binomial rule.
constexpr int kPairs[6][2] = {{0, 0}, {0, 1}, {0, 2}, {1, 1}, {1, 2}, {2, 2}};
constexpr int kTriples[10][3] = {{0, 0, 0}, {0, 0, 1}, {0, 0, 2}, {0, 1, 1}, {0, 1, 2},
                                 {0, 2, 2}, {1, 1, 1}, {1, 1, 2}, {1, 2, 2}, {2, 2, 2}};

struct Moments {
  std::vector<double> q, p[3], s2[6], s3[10], c[3], open2;
  explicit Moments(std::size_t n) : q(n), open2(n) {
    for (auto& v : p) v.assign(n, 0.0);
    for (auto& v : s2) v.assign(n, 0.0);
    for (auto& v : s3) v.assign(n, 0.0);
    for (auto& v : c) v.assign(n, 0.0);
  }
  // Index of the symmetric second moment (a, b) in s2.
  static int pair(int a, int b) {
    if (a > b) std::swap(a, b);
    return a == 0 ? b : (a == 1 ? 2 + b : 5);
  }
};

// Adds charge w at offset d from the centre to a node's moments.
void add_charge(Moments& m, std::size_t k, double w, const double d[3]) {
  m.q[k] += w;
  for (int i = 0; i < 3; ++i) m.p[i][k] += w * d[i];
  for (int j = 0; j < 6; ++j) m.s2[j][k] += w * d[kPairs[j][0]] * d[kPairs[j][1]];
  for (int j = 0; j < 10; ++j) m.s3[j][k] += w * d[kTriples[j][0]] * d[kTriples[j][1]] * d[kTriples[j][2]];
}

Moments charge_moments(const Octree& t, const double* q_sorted, double theta) {
  const auto& nodes = t.nodes();
  Moments m(nodes.size());
  auto centre = [&](std::size_t k) {
    const OctreeNode& nd = nodes[k];
    double l = 0.0;
    for (int d = 0; d < 3; ++d) {
      m.c[d][k] = 0.5 * (nd.lo[d] + nd.hi[d]);
      l = std::max(l, nd.hi[d] - nd.lo[d]);
    }
    // Accepted beyond l / theta of the centre, l the longest side of the
    // cell's box, as gravity's theta means: every source lies within
    // sqrt(3) l / 2 of the centre, so for theta < 1 the expansion converges.
    m.open2[k] = l * l / (theta * theta);
  };
  const std::vector<std::uint32_t>& leaves = t.leaves();
  const double* s[3] = {t.sx(), t.sy(), t.sz()};
  parallel_for(leaves.size(), kLeafGrain, [&](std::size_t b, std::size_t e) {
    for (std::size_t li = b; li < e; ++li) {
      const std::size_t k = leaves[li];
      centre(k);
      for (std::uint32_t i = nodes[k].begin; i < nodes[k].end; ++i) {
        const double d[3] = {s[0][i] - m.c[0][k], s[1][i] - m.c[1][k], s[2][i] - m.c[2][k]};
        add_charge(m, k, q_sorted[i], d);
      }
    }
  });
  // Children have larger indices than their parent (depth-first order).
  for (std::size_t k = nodes.size(); k-- > 0;) {
    const OctreeNode& nd = nodes[k];
    if (nd.leaf) continue;
    centre(k);
    for (std::uint32_t ch = static_cast<std::uint32_t>(k) + 1; ch < nd.next; ch = nodes[ch].next) {
      // The child's moments moved from its centre to this one, offsets
      // d = d_child + s: p' = p + Q s, S'_ab = S_ab + p_a s_b + p_b s_a + Q s_a s_b,
      // O'_abc = O_abc + (S_ab s_c + S_ac s_b + S_bc s_a)
      //   + (p_a s_b s_c + p_b s_a s_c + p_c s_a s_b) + Q s_a s_b s_c.
      const double sh[3] = {m.c[0][ch] - m.c[0][k], m.c[1][ch] - m.c[1][k], m.c[2][ch] - m.c[2][k]};
      const double Q = m.q[ch], pc[3] = {m.p[0][ch], m.p[1][ch], m.p[2][ch]};
      auto S = [&](int a, int b) { return m.s2[Moments::pair(a, b)][ch]; };
      m.q[k] += Q;
      for (int i = 0; i < 3; ++i) m.p[i][k] += pc[i] + Q * sh[i];
      for (int j = 0; j < 6; ++j) {
        const int a = kPairs[j][0], b = kPairs[j][1];
        m.s2[j][k] += S(a, b) + pc[a] * sh[b] + pc[b] * sh[a] + Q * sh[a] * sh[b];
      }
      for (int j = 0; j < 10; ++j) {
        const int a = kTriples[j][0], b = kTriples[j][1], c = kTriples[j][2];
        m.s3[j][k] += m.s3[j][ch] + (S(a, b) * sh[c] + S(a, c) * sh[b] + S(b, c) * sh[a]) +
                      (pc[a] * sh[b] * sh[c] + pc[b] * sh[a] * sh[c] + pc[c] * sh[a] * sh[b]) +
                      Q * sh[a] * sh[b] * sh[c];
      }
    }
  }
  return m;
}

// Interaction list of one group, offsets from the group's centre.
class List {
 public:
  void clear(const double* origin) {
    np_ = nc_ = 0;
    for (int d = 0; d < 3; ++d) o_[d] = origin[d];
  }
  void add_points(const Octree& t, const double* q, std::uint32_t b, std::uint32_t e) {
    grow(points_, np_ + (e - b));
    const double* src[3] = {t.sx(), t.sy(), t.sz()};
    for (std::uint32_t i = b; i < e; ++i, ++np_) {
      for (int d = 0; d < 3; ++d) points_[d][np_] = src[d][i] - o_[d];
      points_[3][np_] = q[i];
    }
  }
  // A cell's terms up to `order` (1: dipole, 2: quadrupole, 3: octupole);
  // the quadrupole as the traceless 3 S - tr(S) I.
  void add_cell(const Moments& m, std::size_t k, int order) {
    grow(cells_, nc_ + 1);
    for (int d = 0; d < 3; ++d) cells_[d][nc_] = m.c[d][k] - o_[d];
    cells_[3][nc_] = m.q[k];
    for (int d = 0; d < 3; ++d) cells_[4 + d][nc_] = m.p[d][k];
    const double tr = m.s2[0][k] + m.s2[3][k] + m.s2[5][k];
    for (int j = 0; j < 6; ++j)
      cells_[7 + j][nc_] = order >= 2 ? 3.0 * m.s2[j][k] - (kPairs[j][0] == kPairs[j][1] ? tr : 0.0) : 0.0;
    for (int j = 0; j < 10; ++j) cells_[13 + j][nc_] = order >= 3 ? m.s3[j][k] : 0.0;
    ++nc_;
  }
  std::size_t points() const { return np_; }
  std::size_t cells() const { return nc_; }
  const double* p(int c) const { return points_[c].data(); }
  detail::ChargeCells cell_list() const {
    auto c = [&](int k) { return cells_[k].data(); };
    detail::ChargeCells out{};
    out.x = c(0), out.y = c(1), out.z = c(2), out.q = c(3), out.px = c(4), out.py = c(5), out.pz = c(6);
    for (int j = 0; j < 6; ++j) out.quad[j] = c(7 + j);
    for (int j = 0; j < 10; ++j) out.oct[j] = c(13 + j);
    out.n = nc_;
    return out;
  }

 private:
  template <std::size_t K>
  static void grow(std::array<std::vector<double>, K>& v, std::size_t need) {
    if (need <= v[0].size()) return;
    const std::size_t cap = std::max(need, 2 * v[0].size() + 256);
    for (auto& a : v) a.resize(cap);
  }
  std::array<std::vector<double>, 4> points_;
  std::array<std::vector<double>, 23> cells_;
  double o_[3] = {0.0, 0.0, 0.0};
  std::size_t np_ = 0, nc_ = 0;
};

}  // namespace

KernelNeeds TreeCoulomb::needs() const {
  KernelNeeds k;
  k.attributes = {Attr::Charge};
  // The tree's topology is shared; its opening radii (of mass) are not used.
  k.octree = {.leaf_size = d_.leaf_size, .theta = -1.0};
  return k;
}

std::string TreeCoulomb::describe() const {
  const char* terms[] = {"", "monopole and dipole", "monopole to quadrupole", "monopole to octupole"};
  return "coulomb_tree: Barnes-Hut with signed charges (" + std::string(terms[d_.order]) +
         " about each cell's centre), theta = " + format_number(d_.theta) + ", leaf " + std::to_string(d_.leaf_size) +
         ", group " + std::to_string(d_.group_size) + ", k = " + format_number(d_.k) +
         ", eps = " + format_number(d_.softening) + "; walks the system's octree";
}

void TreeCoulomb::evaluate(const ForceState& s, double* a, double* phi) const {
  using clock = std::chrono::steady_clock;
  if (!s.octree) throw std::logic_error("coulomb_tree: evaluated without the system's octree");
  const auto t0 = clock::now();
  const Octree& t = *s.octree;
  const std::size_t n = t.size(), stride = s.stride();
  const double* q = s.store.scalar(Attr::Charge);
  std::vector<double> qs(n);
  for (std::size_t k = 0; k < n; ++k) qs[k] = q[t.index(k)];
  const Moments m = charge_moments(t, qs.data(), d_.theta);
  const std::vector<std::uint32_t> groups = detail::find_groups(t, static_cast<std::uint32_t>(d_.group_size));
  const auto& nodes = t.nodes();
  std::vector<double> work(groups.size());
  const double eps2 = d_.softening * d_.softening;
  oneapi::tbb::enumerable_thread_specific<List> lists;
  parallel_for(groups.size(), kGroupGrain, [&](std::size_t b, std::size_t e) {
    List& L = lists.local();
    for (std::size_t g = b; g < e; ++g) {
      const OctreeNode& group = nodes[groups[g]];
      const double origin[3] = {0.5 * (group.lo[0] + group.hi[0]), 0.5 * (group.lo[1] + group.hi[1]),
                                0.5 * (group.lo[2] + group.hi[2])};
      L.clear(origin);
      for (std::uint32_t k = 0; k < nodes.size();) {
        const double c[3] = {m.c[0][k], m.c[1][k], m.c[2][k]};
        if (detail::box_dist2(c, group.lo, group.hi) > m.open2[k]) {
          L.add_cell(m, k, d_.order);
          k = nodes[k].next;
        } else if (nodes[k].leaf) {
          L.add_points(t, qs.data(), nodes[k].begin, nodes[k].end);
          k = nodes[k].next;
        } else {
          ++k;
        }
      }
      work[g] = static_cast<double>(group.end - group.begin) * static_cast<double>(L.points() + L.cells());
      const detail::ChargeCells cells = L.cell_list();
      for (std::uint32_t k = group.begin; k < group.end; ++k) {
        const double xi = t.sx()[k] - origin[0], yi = t.sy()[k] - origin[1], zi = t.sz()[k] - origin[2];
        const detail::GravitySum pp = detail::sum_points(L.p(0), L.p(1), L.p(2), L.p(3), L.points(), xi, yi, zi, eps2);
        const detail::GravitySum pc = detail::field_of_cells<simd::Native<double>>(cells, xi, yi, zi, eps2);
        const std::uint32_t i = t.index(k);
        if (a) {
          const double f = d_.k * qs[k] / s.mass(i);
          // Points: sum_points gives -E; cells: E.
          for (int c = 0; c < 3; ++c) a[c * stride + i] += f * (pc.a[c] - pp.a[c]);
        }
        if (phi) phi[i] = d_.k * (pp.phi + pc.phi - (eps2 > 0.0 ? qs[k] / std::sqrt(eps2) : 0.0));
      }
    }
  });
  stats_.interactions = 0.0;
  for (double w : work) stats_.interactions += w;
  stats_.walk_s = std::chrono::duration<double>(clock::now() - t0).count();
}

void TreeCoulomb::accumulate(const ForceState& s, double* a) const { evaluate(s, a, nullptr); }

void TreeCoulomb::potentials(const ForceState& s, double* phi) const { evaluate(s, nullptr, phi); }

bool TreeCoulomb::particle_energies(const ForceState& s, double* e) const {
  std::vector<double> phi(s.n());
  potentials(s, phi.data());
  detail::add_charge_energies(s, phi.data(), e);
  return true;
}

double TreeCoulomb::potential(const ForceState& s) const {
  std::vector<double> phi(s.n());
  potentials(s, phi.data());
  return detail::charge_energy(s, phi.data());
}

}  // namespace partix
