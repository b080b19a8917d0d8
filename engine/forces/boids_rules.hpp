#pragma once
// The boids rules shared by the generic (visitor) path and the cell-batched
// path: what one agent sums over its neighbours, and how the sums become a
// steering acceleration.
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "../core/simd.hpp"
#include "partix/forces/boids.hpp"

namespace partix::detail {

struct RuleParams {
  double r2 = 0.0;          // interaction radius squared
  double rs2 = 0.0;         // separation radius squared
  double c2 = 0.0;          // fov_cos squared
  bool fov = false;         // a field of view narrower than all around
  bool front_only = false;  // fov_cos >= 0
};

inline RuleParams rule_params(const BoidsDesc& d) {
  return {d.radius * d.radius, d.separation_radius * d.separation_radius, d.fov_cos * d.fov_cos, d.fov_cos > -1.0,
          d.fov_cos >= 0.0};
}

struct RuleSums {
  double count = 0.0;
  double v[3] = {0, 0, 0};    // neighbours' velocities
  double d[3] = {0, 0, 0};    // offsets to the neighbours
  double sep[3] = {0, 0, 0};  // sum of -d / |d|^2 within the separation radius
};

// Field of view: j is seen when cos(angle to j) >= c, i.e. dot >= c |v| |d|,
// tested on squares (no square root per pair): c >= 0 needs dot >= 0 and
// dot^2 >= c^2 v^2 d^2; c < 0 hides only dot < 0 with dot^2 > c^2 v^2 d^2.
inline bool seen(const RuleParams& p, double c2v2, double dot, double d2) {
  return p.front_only ? (dot >= 0.0 && dot * dot >= c2v2 * d2) : !(dot < 0.0 && dot * dot > c2v2 * d2);
}

// Adds one neighbour at offset (dx, dy, dz) with velocity (ux, uy, uz).
// Coincident agents push with no defined direction: left out of separation.
inline void add_neighbour(const RuleParams& p, RuleSums& m, double dx, double dy, double dz, double d2, double ux,
                          double uy, double uz) {
  m.count += 1.0;
  m.v[0] += ux, m.v[1] += uy, m.v[2] += uz;
  m.d[0] += dx, m.d[1] += dy, m.d[2] += dz;
  if (d2 < p.rs2 && d2 > 0.0) {
    const double inv = 1.0 / d2;
    m.sep[0] -= dx * inv, m.sep[1] -= dy * inv, m.sep[2] -= dz * inv;
  }
}

// Soft walls push back within wall_margin of a face (after any clip, so
// that they always win); z is frozen in 2D.
inline void walls_and_plane(const BoidsDesc& d, const double xi[3], double steer[3]) {
  if (d.boundary == FlockBoundary::Walls)
    for (int c = 0; c < d.dimensions; ++c) {
      const double lo = d.box_min[c] + d.wall_margin, hi = d.box_max[c] - d.wall_margin;
      if (xi[c] < lo) steer[c] += d.wall_strength * (lo - xi[c]);
      if (xi[c] > hi) steer[c] -= d.wall_strength * (xi[c] - hi);
    }
  if (d.dimensions == 2) steer[2] = 0.0;
}

// Two unit vectors completing the unit n to an orthonormal basis, without
// a square root or a branch on n's direction (Duff et al. 2017, "Building
// an Orthonormal Basis, Revisited", JCGT 6(1)).
inline void tangent_basis(const Vec3& n, Vec3& p, Vec3& q) {
  const double sign = std::copysign(1.0, n.z);
  const double a = -1.0 / (sign + n.z), b = n.x * n.y * a;
  p = {1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x};
  q = {b, sign + n.y * n.y * a, -n.y};
}

// Weighted rules, clipped to max_force; soft walls after the clip so that
// they always win; z frozen in 2D.
inline void finish_steering(const BoidsDesc& d, const double xi[3], const double vi[3], const RuleSums& m,
                            double steer[3]) {
  for (int c = 0; c < 3; ++c) steer[c] = 0.0;
  if (m.count > 0.0) {
    const double inv = 1.0 / m.count;
    for (int c = 0; c < 3; ++c)
      steer[c] = d.separation * m.sep[c] + d.alignment * (m.v[c] * inv - vi[c]) + d.cohesion * m.d[c] * inv;
  }
  const double f2 = steer[0] * steer[0] + steer[1] * steer[1] + steer[2] * steer[2];
  if (f2 > d.max_force * d.max_force) {
    const double k = d.max_force / std::sqrt(f2);
    for (int c = 0; c < 3; ++c) steer[c] *= k;
  }
  walls_and_plane(d, xi, steer);
}

// Contiguous candidates (structure of arrays), as the cell-batched path
// copies them.
struct CandidateView {
  const double *x, *y, *z, *vx, *vy, *vz;
  std::size_t n;
};

enum class Fov { Off, Front, Wide };

// The rules on V::kLanes candidates at a time, branch-free: the radius and
// field-of-view tests are lane masks, and a candidate's weight (1 or 0) is
// selected by them. Products with a 0/1 weight are exact, so fused or not
// they give the same bits; dd and dot are fused as
// fma(z, z, fma(x, x, y * y)), the grouping the compiler chose when this
// was a `#pragma omp simd` loop (so the rewrite kept its results).
template <Fov kFov, class V>
struct RuleLanes {
  static constexpr int kSums = 10;  // count, v[3], d[3], sep[3]
  V sum[kSums] = {V::zero(), V::zero(), V::zero(), V::zero(), V::zero(),
                  V::zero(), V::zero(), V::zero(), V::zero(), V::zero()};
  V x0, x1, x2, u0, u1, u2, r2, rs2, c2v2;

  RuleLanes(const RuleParams& p, const double xi[3], const double vi[3], double c2v2_)
      : x0(V::set1(xi[0])),
        x1(V::set1(xi[1])),
        x2(V::set1(xi[2])),
        u0(V::set1(vi[0])),
        u1(V::set1(vi[1])),
        u2(V::set1(vi[2])),
        r2(V::set1(p.r2)),
        rs2(V::set1(p.rs2)),
        c2v2(V::set1(c2v2_)) {}

  void add(const CandidateView& c, std::size_t k) {
    const V zero = V::zero(), dx = V::load(c.x + k) - x0, dy = V::load(c.y + k) - x1, dz = V::load(c.z + k) - x2;
    const V dd = fma(dz, dz, fma(dx, dx, dy * dy));
    auto seen = dd <= r2;
    if constexpr (kFov != Fov::Off) {
      const V dot = fma(u2, dz, fma(u0, dx, u1 * dy)), lhs = dot * dot, rhs = c2v2 * dd;
      if constexpr (kFov == Fov::Front)
        seen = seen & (dot >= zero) & (lhs >= rhs);
      else
        seen = seen & ((dot >= zero) | !(lhs > rhs));
    }
    const V w = select(seen, V::set1(1.0), zero);
    // Coincident agents (dd = 0, the agent itself among them) push with no
    // defined direction: left out of separation.
    const V inv = select(seen & (dd < rs2) & (dd > zero), V::set1(1.0) / dd, zero);
    sum[0] = sum[0] + w;
    sum[1] = fma(w, V::load(c.vx + k), sum[1]);
    sum[2] = fma(w, V::load(c.vy + k), sum[2]);
    sum[3] = fma(w, V::load(c.vz + k), sum[3]);
    sum[4] = fma(w, dx, sum[4]), sum[5] = fma(w, dy, sum[5]), sum[6] = fma(w, dz, sum[6]);
    sum[7] = fnma(dx, inv, sum[7]), sum[8] = fnma(dy, inv, sum[8]), sum[9] = fnma(dz, inv, sum[9]);
  }
};

// Whole blocks in V's lanes, the remainder (< V::kLanes) one at a time
// into lane 0, then the lanes added in order: again the order of the
// compiler's vectorised loop this replaced. Fixed at compile time, so the
// sums do not depend on the thread count.
template <Fov kFov, class V>
void sum_lanes(const RuleParams& p, const double xi[3], const double vi[3], double c2v2, const CandidateView& c,
               double total[]) {
  constexpr int kSums = RuleLanes<kFov, V>::kSums;
  RuleLanes<kFov, V> wide(p, xi, vi, c2v2);
  std::size_t k = 0;
  for (; k + V::kLanes <= c.n; k += V::kLanes) wide.add(c, k);
  double lanes[kSums][V::kLanes];
  RuleLanes<kFov, simd::Scalar<double>> rest(p, xi, vi, c2v2);
  for (int s = 0; s < kSums; ++s) wide.sum[s].store(lanes[s]), rest.sum[s] = {lanes[s][0]};
  for (; k < c.n; ++k) rest.add(c, k);
  for (int s = 0; s < kSums; ++s) {
    total[s] = rest.sum[s].v;
    for (std::size_t l = 1; l < V::kLanes; ++l) total[s] += lanes[s][l];
  }
}

// Adds the rules' sums over the candidates to out. The agent itself is
// among them (its own cell) and passes every test (d = 0): its unit of
// count and its velocity are taken back after the loop, which keeps index
// comparisons out of the vector loop. The field-of-view mode is a template
// argument, so each loop is branch-free.
template <class V>
void sum_candidates(const RuleParams& p, const double xi[3], const double vi[3], const CandidateView& c,
                    RuleSums& out) {
  const double speed2 = vi[0] * vi[0] + vi[1] * vi[1] + vi[2] * vi[2];
  const double c2v2 = p.c2 * speed2;
  double t[10];
  if (!(p.fov && speed2 > 0.0))
    sum_lanes<Fov::Off, V>(p, xi, vi, c2v2, c, t);
  else if (p.front_only)
    sum_lanes<Fov::Front, V>(p, xi, vi, c2v2, c, t);
  else
    sum_lanes<Fov::Wide, V>(p, xi, vi, c2v2, c, t);
  out.count += t[0] - 1.0;
  for (int k = 0; k < 3; ++k) out.v[k] += t[1 + k] - vi[k], out.d[k] += t[4 + k], out.sep[k] += t[7 + k];
}

bool boids_by_cells(const BoidsDesc& d, const ForceState& s, double* a);
/// The zone model (BoidsDesc::rules = Zones): adds each agent's turn.
void zones_accumulate(const BoidsDesc& d, const ForceState& s, double* a);

// An agent's neighbours within the radius, in the order they are summed:
// offsets d = x_j - x_i, squared distances, velocities.
struct NeighbourList {
  const double *dx, *dy, *dz, *d2, *vx, *vy, *vz;
  std::size_t n;
};
// The zones' steering of one agent (id: its heading error's stream at
// time t) from a list of its neighbours, as zones_accumulate() finds it
// from a neighbour structure; false when it has no heading yet.
bool zone_steer(const BoidsDesc& d, double t, std::uint64_t id, const double xi[3], const double vi[3],
                const NeighbourList& nb, double steer[3]);

}  // namespace partix::detail
