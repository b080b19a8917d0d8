#pragma once
/// \file
/// The collider interface. Colliders are resolved in the collide phase:
/// each moves a particle that penetrates it back to its surface and responds
/// with restitution and Coulomb friction. A particle's radius counts where
/// the scene has radii. Each collider is one plug-in file (colliders/).
#include <cstddef>
#include <memory>
#include <span>
#include <string>
#include <string_view>

#include "partix/core/particle_store.hpp"

namespace partix {

/// One particle as a collider sees it (a copy, written back on contact).
struct ColliderParticle {
  double x[3];
  double v[3];
  double r;
};

class Collider {
 public:
  virtual ~Collider() = default;
  virtual std::string_view name() const = 0;
  /// One line for `partix info`.
  virtual std::string describe() const = 0;
  /// Moves p out of the collider and responds; returns whether it touched.
  virtual bool resolve(ColliderParticle& p) const = 0;
};

/// Applies every collider to every unpinned particle, in order; returns the
/// number of particles that touched one (the system needs to know whether
/// positions moved).
std::size_t resolve_collisions(std::span<const std::unique_ptr<Collider>> colliders, ParticleStore& store);

/// The response at a contact with outward unit normal n: the approaching
/// normal velocity is reflected with restitution e, and the tangential
/// velocity reduced by the Coulomb impulse mu (1 + e) |v_n|, never reversed.
void respond(ColliderParticle& p, const double n[3], double e, double mu);

}  // namespace partix
