#include "partix/system/collider.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>

#include "partix/core/parallel.hpp"

namespace partix {
namespace {

struct Particle {
  double x[3];
  double v[3];
  double r;
};

// Response at a contact with outward unit normal n: reflect the approaching
// normal velocity with restitution e, and reduce the tangential velocity by
// the Coulomb impulse mu * (1 + e) |v_n|, never reversing it.
void respond(Particle& p, const double n[3], double e, double mu) {
  const double vn = p.v[0] * n[0] + p.v[1] * n[1] + p.v[2] * n[2];
  if (vn >= 0.0) return;
  double vt[3];
  for (int c = 0; c < 3; ++c) vt[c] = p.v[c] - vn * n[c];
  const double vt_len = std::sqrt(vt[0] * vt[0] + vt[1] * vt[1] + vt[2] * vt[2]);
  const double keep = vt_len > 0.0 ? std::max(0.0, 1.0 - mu * (1.0 + e) * (-vn) / vt_len) : 0.0;
  for (int c = 0; c < 3; ++c) p.v[c] = keep * vt[c] - e * vn * n[c];
}

bool collide(Particle& p, const PlaneDesc& d) {
  const double len = norm(d.normal);
  const double n[3] = {d.normal.x / len, d.normal.y / len, d.normal.z / len};
  const double dist = (p.x[0] - d.point.x) * n[0] + (p.x[1] - d.point.y) * n[1] + (p.x[2] - d.point.z) * n[2] - p.r;
  if (dist >= 0.0) return false;
  for (int c = 0; c < 3; ++c) p.x[c] -= dist * n[c];
  respond(p, n, d.restitution, d.friction);
  return true;
}

bool collide(Particle& p, const BoxDesc& d) {
  const double lo[3] = {d.min.x, d.min.y, d.min.z};
  const double hi[3] = {d.max.x, d.max.y, d.max.z};
  bool hit = false;
  if (d.inside) {
    // Each face is a plane; a corner contact is two or three face contacts.
    for (int c = 0; c < 3; ++c) {
      double n[3] = {0.0, 0.0, 0.0};
      if (p.x[c] < lo[c] + p.r) {
        p.x[c] = lo[c] + p.r;
        n[c] = 1.0;
      } else if (p.x[c] > hi[c] - p.r) {
        p.x[c] = hi[c] - p.r;
        n[c] = -1.0;
      } else {
        continue;
      }
      respond(p, n, d.restitution, d.friction);
      hit = true;
    }
    return hit;
  }
  // Obstacle: push out through the face of least penetration.
  int best = -1;
  double best_depth = 0.0, best_sign = 0.0;
  for (int c = 0; c < 3; ++c) {
    const double below = p.x[c] - (lo[c] - p.r);
    const double above = (hi[c] + p.r) - p.x[c];
    if (below <= 0.0 || above <= 0.0) return false;
    const double depth = std::min(below, above);
    if (best < 0 || depth < best_depth) {
      best = c;
      best_depth = depth;
      best_sign = below < above ? -1.0 : 1.0;
    }
  }
  double n[3] = {0.0, 0.0, 0.0};
  n[best] = best_sign;
  p.x[best] += best_sign * best_depth;
  respond(p, n, d.restitution, d.friction);
  return true;
}

}  // namespace

std::size_t resolve_collisions(std::span<const ColliderDesc> colliders, ParticleStore& store) {
  if (colliders.empty()) return 0;
  const std::size_t st = store.stride();
  double* x = store.vec(Attr::Position);
  double* v = store.vec(Attr::Velocity);
  const double* radius = store.has(Attr::Radius) ? store.scalar(Attr::Radius) : nullptr;
  const std::uint8_t* pinned = store.has(Attr::Pinned) ? store.flags(Attr::Pinned) : nullptr;
  // An integer count (order-free) is safe to gather with an atomic.
  std::atomic<std::size_t> contacts{0};
  parallel_for(store.size(), kElementGrain, [&](std::size_t b, std::size_t e) {
    std::size_t local = 0;
    for (std::size_t i = b; i < e; ++i) {
      if (pinned && pinned[i]) continue;
      Particle p{{x[i], x[st + i], x[2 * st + i]}, {v[i], v[st + i], v[2 * st + i]}, radius ? radius[i] : 0.0};
      bool hit = false;
      for (const ColliderDesc& c : colliders) hit |= std::visit([&](const auto& d) { return collide(p, d); }, c);
      if (!hit) continue;
      ++local;
      for (int c = 0; c < 3; ++c) {
        x[c * st + i] = p.x[c];
        v[c * st + i] = p.v[c];
      }
    }
    contacts += local;
  });
  return contacts.load();
}

}  // namespace partix
