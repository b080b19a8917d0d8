// The zone model of Couzin et al. (2002) as the boids kernel's second rule
// set. Each agent finds its desired direction from three zones, the
// direction is given its Gaussian error, and the heading turns toward it by
// at most turn_rate * tau: the kernel returns the acceleration
// (v_new - v) / tau, so that semi-implicit Euler at dt = tau performs the
// paper's update (new heading first, then x += v tau). constrain() keeps
// the speed exactly constant.
#include <algorithm>
#include <cmath>

#include <bit>
#include <cstdint>

#include "boids_rules.hpp"
#include "partix/core/parallel.hpp"
#include "partix/core/rng.hpp"
#include "partix/spatial/neighbors.hpp"

namespace partix::detail {
namespace {

struct ZoneSums {
  int repulse = 0, orient = 0, attract = 0;  // neighbours (others) in each zone
  double r[3] = {0, 0, 0};                   // sum of unit offsets to the neighbours in the zone of repulsion
  double o[3] = {0, 0, 0};                   // sum of the unit headings in the zone of orientation
  double a[3] = {0, 0, 0};                   // sum of unit offsets in the zone of attraction
};

bool normalise(double u[3]) {
  const double n = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
  if (!(n > 0.0)) return false;
  for (int c = 0; c < 3; ++c) u[c] /= n;
  return true;
}

// The desired direction of the paper's rules; false when no neighbour
// (or cancelling ones) leave the heading as it is.
// The paper's eq. 2 sums the headings j = 1..n_o of the zone of
// orientation, the agent's own among them (eqs. 1 and 3 exclude it:
// j != i); the cases are told by the other agents in each zone.
bool desired(const ZoneSums& z, const double h[3], double out[3]) {
  if (z.repulse > 0) {
    for (int c = 0; c < 3; ++c) out[c] = -z.r[c];
    return normalise(out);
  }
  double o[3] = {z.o[0] + h[0], z.o[1] + h[1], z.o[2] + h[2]}, a[3] = {z.a[0], z.a[1], z.a[2]};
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

// The desired direction d with its error: turned by the angle |g| toward
// the tangent direction of g, a Gaussian of sd sigma per tangent axis (the
// spherically wrapped Gaussian of the paper; in 2D one axis, in the plane).
void add_error(double d[3], double sigma, int dims, Rng& rng) {
  const Vec3 n{d[0], d[1], d[2]};
  Vec3 p{-n.y, n.x, 0.0}, q{};
  const double g1 = sigma * rng.normal(), g2 = dims == 2 ? 0.0 : sigma * rng.normal();
  if (dims == 2) {
    const double np = norm(p);
    if (!(np > 0.0)) return;
    p = p * (1.0 / np);
  } else {
    tangent_basis(n, p, q);
  }
  const double angle = std::sqrt(g1 * g1 + g2 * g2);
  if (!(angle > 0.0)) return;
  const Vec3 t = (p * g1 + q * g2) * (1.0 / angle);
  const Vec3 r = n * std::cos(angle) + t * std::sin(angle);
  d[0] = r.x, d[1] = r.y, d[2] = r.z;
}

// A stream per evaluated time: the semi-implicit Euler step evaluates once,
// and a state evaluated again (diagnostics) draws the same errors.
std::uint64_t time_stream(double t) {
  std::uint64_t z = std::bit_cast<std::uint64_t>(t) + 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return rng_stream(RngDomain::Noise, z ^ (z >> 31));
}

}  // namespace

namespace {

// One agent's steering from its neighbours: for_each(visit) calls
// visit(dx, dy, dz, d2, ux, uy, uz) for each neighbour within the radius
// (offset, squared distance, velocity). False: the agent has no heading
// yet (constrain() gives one) and adds nothing.
template <class ForEach>
bool zone_agent(const BoidsDesc& d, const RuleParams& rp, std::uint64_t stream, std::uint64_t id, const double xi[3],
                const double vi[3], ForEach&& for_each, double steer[3]) {
  const double rr2 = d.repulsion_radius * d.repulsion_radius, ro2 = d.orientation_radius * d.orientation_radius;
  const double most = d.turn_rate * d.tau;
  const double speed2 = vi[0] * vi[0] + vi[1] * vi[1] + vi[2] * vi[2];
  const double c2v2 = rp.c2 * speed2;
  const bool use_fov = rp.fov && speed2 > 0.0;
  ZoneSums z;
  for_each([&](double dx, double dy, double dz, double d2, double ux, double uy, double uz) {
    if (!(d2 > 0.0)) return;  // a coincident agent has no direction
    if (use_fov && !seen(rp, c2v2, vi[0] * dx + vi[1] * dy + vi[2] * dz, d2)) return;
    const double inv = 1.0 / std::sqrt(d2);
    if (d2 < rr2) {
      ++z.repulse;
      z.r[0] += dx * inv, z.r[1] += dy * inv, z.r[2] += dz * inv;
    } else if (d2 < ro2) {
      double u[3] = {ux, uy, uz};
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
  if (!normalise(h)) return false;
  // No neighbour (or cancelling ones): the desired direction is the
  // heading, and it still takes the error.
  double want[3] = {h[0], h[1], h[2]}, next[3] = {h[0], h[1], h[2]};
  if (desired(z, h, want) && d.dimensions == 2) want[2] = 0.0;
  if (!normalise(want)) want[0] = h[0], want[1] = h[1], want[2] = h[2];
  if (d.direction_noise > 0.0) {
    Rng rng(d.seed, stream, id);
    add_error(want, d.direction_noise, d.dimensions, rng);
  }
  turn(h, want, most, next);
  for (int c = 0; c < 3; ++c) steer[c] = (d.speed * next[c] - vi[c]) / d.tau;
  walls_and_plane(d, xi, steer);
  return true;
}

}  // namespace

void zones_accumulate(const BoidsDesc& d, const ForceState& s, double* a) {
  const Neighbors* nb = s.neighbors;
  const PointsView pts = s.points();
  const std::size_t st = s.stride();
  const double* v = s.v;
  const RuleParams rp = rule_params(d);
  const std::uint64_t stream = time_stream(s.t);
  const std::uint64_t* ids = s.store.ids();
  parallel_for(s.n(), 64, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      const double xi[3] = {pts(i, 0), pts(i, 1), pts(i, 2)};
      const double vi[3] = {v[i], v[st + i], v[2 * st + i]};
      auto each = [&](auto&& visit) {
        nb->for_each(pts, i, d.radius, [&](std::uint32_t j, double dx, double dy, double dz, double d2) {
          visit(dx, dy, dz, d2, v[j], v[st + j], v[2 * st + j]);
        });
      };
      double steer[3];
      if (!zone_agent(d, rp, stream, ids[i], xi, vi, each, steer)) continue;
      for (int c = 0; c < 3; ++c) a[c * st + i] += steer[c];
    }
  });
}

bool zone_steer(const BoidsDesc& d, double t, std::uint64_t id, const double xi[3], const double vi[3],
                const NeighbourList& nb, double steer[3]) {
  auto each = [&](auto&& visit) {
    for (std::size_t k = 0; k < nb.n; ++k) visit(nb.dx[k], nb.dy[k], nb.dz[k], nb.d2[k], nb.vx[k], nb.vy[k], nb.vz[k]);
  };
  return zone_agent(d, rule_params(d), time_stream(t), id, xi, vi, each, steer);
}

}  // namespace partix::detail
