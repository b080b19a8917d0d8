#pragma once
/// \file
/// Emitter shapes: where an emitter places new particles. Each is a
/// parameter struct with sample(); the scene names it with `shape`.
#include <string_view>

#include "partix/core/rng.hpp"
#include "partix/core/vec3.hpp"

namespace partix {

/// Every particle at one point.
struct PointShape {
  static constexpr std::string_view kType = "point";
  Vec3 center{};
  Vec3 sample(Rng& rng, const Vec3& axis) const;
};

/// Uniform in a ball.
struct SphereShape {
  static constexpr std::string_view kType = "sphere";
  Vec3 center{};
  double radius = 0.0;
  Vec3 sample(Rng& rng, const Vec3& axis) const;
};

/// Uniform in an axis-aligned box.
struct BoxShape {
  static constexpr std::string_view kType = "box";
  Vec3 min{};
  Vec3 max{};
  Vec3 sample(Rng& rng, const Vec3& axis) const;
};

/// Uniform on a disk whose normal is the emitter's direction.
struct DiskShape {
  static constexpr std::string_view kType = "disk";
  Vec3 center{};
  double radius = 0.0;
  Vec3 sample(Rng& rng, const Vec3& axis) const;
};

/// Orthonormal basis (u, w) perpendicular to the unit vector n.
void perpendicular_basis(const Vec3& n, Vec3& u, Vec3& w);

}  // namespace partix
