#pragma once
#include <memory>
#include <string_view>

#include "partix/core/vec3.hpp"
#include "partix/system/collider.hpp"

namespace partix {

/// An axis-aligned box: a container (particles kept inside, each face a
/// plane) or an obstacle (pushed out through the face of least penetration).
struct BoxDesc {
  static constexpr std::string_view kType = "box";
  Vec3 min{-1.0, -1.0, -1.0};
  Vec3 max{1.0, 1.0, 1.0};
  bool inside = true;  ///< true: particles are kept inside (a container); false: outside (an obstacle)
  double restitution = 0.5;
  double friction = 0.0;
  std::unique_ptr<Collider> build() const;
};

}  // namespace partix
