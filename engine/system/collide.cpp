#include <algorithm>
#include <atomic>
#include <cmath>

#include "partix/core/parallel.hpp"
#include "partix/system/collider.hpp"

namespace partix {

void respond(ColliderParticle& p, const double n[3], double e, double mu) {
  const double vn = p.v[0] * n[0] + p.v[1] * n[1] + p.v[2] * n[2];
  if (vn >= 0.0) return;
  double vt[3];
  for (int c = 0; c < 3; ++c) vt[c] = p.v[c] - vn * n[c];
  const double vt_len = std::sqrt(vt[0] * vt[0] + vt[1] * vt[1] + vt[2] * vt[2]);
  const double keep = vt_len > 0.0 ? std::max(0.0, 1.0 - mu * (1.0 + e) * (-vn) / vt_len) : 0.0;
  for (int c = 0; c < 3; ++c) p.v[c] = keep * vt[c] - e * vn * n[c];
}

std::size_t resolve_collisions(std::span<const std::unique_ptr<Collider>> colliders, ParticleStore& store) {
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
      ColliderParticle p{{x[i], x[st + i], x[2 * st + i]}, {v[i], v[st + i], v[2 * st + i]}, radius ? radius[i] : 0.0};
      bool hit = false;
      for (const auto& c : colliders) hit |= c->resolve(p);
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
