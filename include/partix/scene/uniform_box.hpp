#pragma once
#include <cstdint>
#include <string_view>
#include <vector>

#include "partix/core/vec3.hpp"
#include "partix/plugin/descs.hpp"

namespace partix {

/// `count` particles uniform in a box with speed `speed` in uniformly random
/// directions (in the x-y plane at the box's mid z for 2D), plus `velocity`.
struct UniformBoxDesc {
  static constexpr std::string_view kType = "uniform_box";
  std::int64_t count = 1000;
  Vec3 min{0.0, 0.0, 0.0};
  Vec3 max{1.0, 1.0, 1.0};
  double speed = 1.0;
  Vec3 velocity{};
  int dimensions = 3;

  std::size_t particles() const { return static_cast<std::size_t>(count); }
  void masses(const SceneDesc& s, std::vector<double>& out) const;
  void place(PlaceContext& c) const;
};

}  // namespace partix
