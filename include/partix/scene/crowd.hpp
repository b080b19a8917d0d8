#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "partix/core/vec3.hpp"
#include "partix/plugin/descs.hpp"

namespace partix {

/// Agents for the social_force kernel, placed at random without overlap in
/// a rectangle of the plan: none touching a wall or an agent placed before
/// (by this generator, another or a body), radii uniform in [radius_min, radius_max], desired speeds
/// normal about speed (speed_sd; cut at 3 sd and at 0.1 m/s), at rest, z = 0.
struct CrowdDesc {
  static constexpr std::string_view kType = "crowd";
  double region[4] = {0.0, 0.0, 10.0, 10.0};  ///< xmin, ymin, xmax, ymax (m)
  std::int64_t count = 0;                     ///< agents (or from density)
  double density = 0.0;                       ///< persons per m^2 of the region, when count is 0
  double radius_min = 0.25, radius_max = 0.35;
  double speed = 1.34, speed_sd = 0.0;  ///< desired speed, m/s
  double mass = 80.0;                   ///< kg
  std::string exit{};                   ///< the exit these agents walk to (empty: the nearest)
  std::optional<Vec3> direction{};      ///< their own fixed walking direction (a corridor's stream)
  std::size_t particles() const;
  AttrSet attributes() const;
  void masses(const SceneDesc& s, std::vector<double>& out) const;
  void check(const SceneDesc& s, Keys& k) const;
  void place(PlaceContext& c) const;
};

}  // namespace partix
