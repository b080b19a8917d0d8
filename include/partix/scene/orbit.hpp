#pragma once
#include <optional>
#include <string_view>
#include <vector>

#include "partix/core/vec3.hpp"
#include "partix/plugin/descs.hpp"

namespace partix {

/// One body on a Kepler orbit about a central attractor, placed at
/// pericentre on +x of the centre and moving in +y.
struct OrbitDesc {
  static constexpr std::string_view kType = "orbit";
  double semi_major_axis = 1.0;
  double eccentricity = 0.0;
  double gm = 1.0;  ///< the attractor's GM (the loader takes the scene's)
  Vec3 center{};
  std::optional<double> mass{};

  std::size_t particles() const { return 1; }
  void masses(const SceneDesc& s, std::vector<double>& out) const;
  void place(PlaceContext& c) const;
};

}  // namespace partix
