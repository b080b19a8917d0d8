// The zone model of Couzin et al. (2002) as the boids kernel's second rule
// set. Each agent finds its desired direction from three zones, then turns
// toward it by at most turn_rate * tau: the kernel returns the acceleration
// (v_new - v) / tau, so that semi-implicit Euler at dt = tau performs the
// paper's update exactly (new heading first, then x += v tau). Constant
// speed and the Gaussian direction noise are applied in constrain().
#include <algorithm>
#include <cmath>

#include "boids_rules.hpp"
#include "partix/core/parallel.hpp"
#include "partix/spatial/neighbors.hpp"

namespace partix::detail {
namespace {

struct ZoneSums {
  int repulse = 0, orient = 0, attract = 0;
  double r[3] = {0, 0, 0};  // sum of unit offsets to the neighbours in the zone of repulsion
  double o[3] = {0, 0, 0};  // sum of the unit headings in the zone of orientation
  double a[3] = {0, 0, 0};  // sum of unit offsets in the zone of attraction
};

bool normalise(double u[3]) {
  const double n = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
  if (!(n > 0.0)) return false;
  for (int c = 0; c < 3; ++c) u[c] /= n;
  return true;
}

// The desired direction of the paper's rules; false when no neighbour
// (or cancelling ones) leave the heading as it is.
bool desired(const ZoneSums& z, double out[3]) {
  if (z.repulse > 0) {
    for (int c = 0; c < 3; ++c) out[c] = -z.r[c];
    return normalise(out);
  }
  double o[3] = {z.o[0], z.o[1], z.o[2]}, a[3] = {z.a[0], z.a[1], z.a[2]};
  const bool has_o = z.orient > 0 && normalise(o), has_a = z.attract > 0 && normalise(a);
  if (!has_o && !has_a) return false;
  for (int c = 0; c < 3; ++c) out[c] = has_o && has_a ? 0.5 * (o[c] + a[c]) : has_o ? o[c] : a[c];
  return normalise(out);
}

// h turned toward d by at most `most` radians, in the plane of the two.
void turn(const double h[3], const double d[3], double most, double out[3]) {
  const double cosang = std::clamp(h[0] * d[0] + h[1] * d[1] + h[2] * d[2], -1.0, 1.0);
  const double angle = std::acos(cosang);
  if (angle <= most) {
    for (int c = 0; c < 3; ++c) out[c] = d[c];
    return;
  }
  double p[3] = {d[0] - cosang * h[0], d[1] - cosang * h[1], d[2] - cosang * h[2]};
  if (!normalise(p)) {
    // d opposite to h: any perpendicular; the one in the xy plane first
    // (2D flocks stay in it).
    p[0] = -h[1], p[1] = h[0], p[2] = 0.0;
    if (!normalise(p)) p[0] = 1.0, p[1] = 0.0, p[2] = 0.0;
  }
  const double cm = std::cos(most), sm = std::sin(most);
  for (int c = 0; c < 3; ++c) out[c] = cm * h[c] + sm * p[c];
}

}  // namespace

void zones_accumulate(const BoidsDesc& d, const ForceState& s, double* a) {
  const Neighbors* nb = s.neighbors;
  const PointsView pts = s.points();
  const std::size_t st = s.stride();
  const double* v = s.v;
  const RuleParams rp = rule_params(d);
  const double rr2 = d.repulsion_radius * d.repulsion_radius, ro2 = d.orientation_radius * d.orientation_radius;
  const double most = d.turn_rate * d.tau;
  parallel_for(s.n(), 64, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      const double xi[3] = {pts(i, 0), pts(i, 1), pts(i, 2)};
      const double vi[3] = {v[i], v[st + i], v[2 * st + i]};
      const double speed2 = vi[0] * vi[0] + vi[1] * vi[1] + vi[2] * vi[2];
      const double c2v2 = rp.c2 * speed2;
      const bool use_fov = rp.fov && speed2 > 0.0;
      ZoneSums z;
      nb->for_each(pts, i, d.radius, [&](std::uint32_t j, double dx, double dy, double dz, double d2) {
        if (!(d2 > 0.0)) return;  // a coincident agent has no direction
        if (use_fov && !seen(rp, c2v2, vi[0] * dx + vi[1] * dy + vi[2] * dz, d2)) return;
        const double inv = 1.0 / std::sqrt(d2);
        if (d2 < rr2) {
          ++z.repulse;
          z.r[0] += dx * inv, z.r[1] += dy * inv, z.r[2] += dz * inv;
        } else if (d2 < ro2) {
          double u[3] = {v[j], v[st + j], v[2 * st + j]};
          if (!normalise(u)) return;
          ++z.orient;
          for (int c = 0; c < 3; ++c) z.o[c] += u[c];
        } else {
          ++z.attract;
          z.a[0] += dx * inv, z.a[1] += dy * inv, z.a[2] += dz * inv;
        }
      });
      double h[3] = {vi[0], vi[1], vi[2]};
      if (d.dimensions == 2) h[2] = 0.0;
      if (!normalise(h)) continue;  // no heading yet: constrain() gives one
      double want[3], next[3] = {h[0], h[1], h[2]};
      if (desired(z, want)) {
        if (d.dimensions == 2) want[2] = 0.0;
        if (normalise(want)) turn(h, want, most, next);
      }
      double steer[3];
      for (int c = 0; c < 3; ++c) steer[c] = (d.speed * next[c] - vi[c]) / d.tau;
      if (d.boundary == FlockBoundary::Walls)
        for (int c = 0; c < d.dimensions; ++c) {
          const double lo = d.box_min[c] + d.wall_margin, hi = d.box_max[c] - d.wall_margin;
          if (xi[c] < lo) steer[c] += d.wall_strength * (lo - xi[c]);
          if (xi[c] > hi) steer[c] -= d.wall_strength * (xi[c] - hi);
        }
      if (d.dimensions == 2) steer[2] = 0.0;
      for (int c = 0; c < 3; ++c) a[c * st + i] += steer[c];
    }
  });
}

}  // namespace partix::detail
