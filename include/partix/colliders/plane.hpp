#pragma once
#include <memory>
#include <string_view>

#include "partix/core/vec3.hpp"
#include "partix/system/collider.hpp"

namespace partix {

/// An infinite plane; particles are kept on the side its normal points to.
struct PlaneDesc {
  static constexpr std::string_view kType = "plane";
  Vec3 point{};                ///< a point on the plane
  Vec3 normal{0.0, 0.0, 1.0};  ///< side particles are kept on (normalised on use)
  double restitution = 0.5;    ///< normal velocity kept after impact, 0..1
  double friction = 0.0;       ///< Coulomb coefficient, >= 0
  std::unique_ptr<Collider> build() const;
};

}  // namespace partix
