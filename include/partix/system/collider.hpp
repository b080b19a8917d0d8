#pragma once
// Particle-collider contacts resolved in the collide phase: positional
// projection onto the surface plus a velocity response with restitution and
// Coulomb friction. A particle's radius counts where the scene has radii.
#include <variant>

#include "partix/core/particle_store.hpp"
#include "partix/core/vec3.hpp"

namespace partix {

struct PlaneDesc {
  Vec3 point{};                // a point on the plane
  Vec3 normal{0.0, 0.0, 1.0};  // side particles are kept on (normalised on use)
  double restitution = 0.5;    // normal velocity kept after impact, 0..1
  double friction = 0.0;       // Coulomb coefficient, >= 0
};

struct BoxDesc {
  Vec3 min{-1.0, -1.0, -1.0};
  Vec3 max{1.0, 1.0, 1.0};
  bool inside = true;  // true: particles are kept inside (a container); false: outside (an obstacle)
  double restitution = 0.5;
  double friction = 0.0;
};

using ColliderDesc = std::variant<PlaneDesc, BoxDesc>;

// Applies every collider to every particle; returns the number of contacts
// resolved (the system needs to know whether positions moved).
std::size_t resolve_collisions(std::span<const ColliderDesc> colliders, ParticleStore& store);

}  // namespace partix
