// Order parameters that tell a flock from a swarm: polarisation, milling,
// radius of gyration, nearest-neighbour distance, clusters.
#include <cmath>
#include <numeric>

#include "partix/core/parallel.hpp"
#include "partix/forces/boids.hpp"
#include "partix/spatial/kdtree.hpp"

namespace partix {
namespace {

// Union-find with path halving; sequential so the labels are the same for
// any thread count (only the count is reported, which is order-free).
struct Components {
  std::vector<std::uint32_t> parent;
  explicit Components(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
  std::uint32_t find(std::uint32_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  }
  void join(std::uint32_t a, std::uint32_t b) {
    a = find(a), b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

}  // namespace

FlockMeasures measure_flock(const ParticleStore& store, const PeriodicBox& box, double radius) {
  FlockMeasures m;
  const std::size_t n = store.size(), st = store.stride();
  if (n == 0) return m;
  const double* x = store.vec(Attr::Position);
  const double* v = store.vec(Attr::Velocity);
  const double inv_n = 1.0 / static_cast<double>(n);
  // Centroid (plain mean; in a periodic box milling and gyration describe
  // the unwrapped cloud, as is usual for a single flock).
  const auto c = deterministic_sum<3>(n, [&](std::size_t i, std::array<double, 3>& a) {
    for (int k = 0; k < 3; ++k) a[k] += x[k * st + i];
  });
  const double cx = c[0] * inv_n, cy = c[1] * inv_n, cz = c[2] * inv_n;
  const auto s = deterministic_sum<7>(n, [&](std::size_t i, std::array<double, 7>& a) {
    const double h[3] = {v[i], v[st + i], v[2 * st + i]};
    const double sp = std::sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2]);
    const double r[3] = {x[i] - cx, x[st + i] - cy, x[2 * st + i] - cz};
    const double rl = std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
    a[6] += rl * rl;
    if (sp == 0.0) return;
    const double u[3] = {h[0] / sp, h[1] / sp, h[2] / sp};
    a[0] += u[0], a[1] += u[1], a[2] += u[2];
    if (rl == 0.0) return;
    a[3] += (r[1] * u[2] - r[2] * u[1]) / rl;
    a[4] += (r[2] * u[0] - r[0] * u[2]) / rl;
    a[5] += (r[0] * u[1] - r[1] * u[0]) / rl;
  });
  m.polarisation = std::sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]) * inv_n;
  m.milling = std::sqrt(s[3] * s[3] + s[4] * s[4] + s[5] * s[5]) * inv_n;
  m.gyration_radius = std::sqrt(s[6] * inv_n);
  if (n < 2) {
    m.clusters = 1;
    return m;
  }
  const PointsView pts{x, st, n};
  KdTree tree;
  tree.build(pts, box);
  std::vector<double> nn(n, 0.0);
  parallel_for(n, 256, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i)
      tree.for_each_nearest(pts, i, 1,
                            [&](std::uint32_t, double, double, double, double d2) { nn[i] = std::sqrt(d2); });
  });
  m.mean_nn_distance = deterministic_sum(n, [&](std::size_t i) { return nn[i]; }) * inv_n;
  Components comp(n);
  for (std::size_t i = 0; i < n; ++i)
    tree.for_each_neighbor(pts, i, radius, [&](std::uint32_t j, double, double, double, double) {
      if (j > i) comp.join(static_cast<std::uint32_t>(i), j);
    });
  std::size_t roots = 0;
  for (std::size_t i = 0; i < n; ++i) roots += comp.find(static_cast<std::uint32_t>(i)) == i;
  m.clusters = static_cast<double>(roots);
  return m;
}

}  // namespace partix
