#pragma once
// The boids rules shared by the generic (visitor) path and the cell-batched
// path: what one agent sums over its neighbours, and how the sums become a
// steering acceleration.
#include <cmath>
#include <cstddef>
#include <cstdint>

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
  if (d.boundary == FlockBoundary::Walls)
    for (int c = 0; c < d.dimensions; ++c) {
      const double lo = d.box_min[c] + d.wall_margin, hi = d.box_max[c] - d.wall_margin;
      if (xi[c] < lo) steer[c] += d.wall_strength * (lo - xi[c]);
      if (xi[c] > hi) steer[c] -= d.wall_strength * (xi[c] - hi);
    }
  if (d.dimensions == 2) steer[2] = 0.0;
}

bool boids_by_cells(const BoidsDesc& d, const ForceState& s, double* a);

}  // namespace partix::detail
