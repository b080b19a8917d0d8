#pragma once
#include <optional>
#include <string_view>
#include <vector>

#include "partix/core/vec3.hpp"
#include "partix/plugin/descs.hpp"

namespace partix {

/// A mass-spring rope from start to end: `count` particles, springs between
/// neighbours at their initial spacing.
struct RopeDesc {
  static constexpr std::string_view kType = "rope";
  int count = 20;
  Vec3 start{0.0, 0.0, 0.0};
  Vec3 end{1.0, 0.0, 0.0};
  std::optional<double> mass{};  ///< per particle; unset: the uniform mass
  double stiffness = 1e3;        ///< ks, force / length
  double damping = 1.0;          ///< kd, force * time / length
  bool pin_start = true;
  bool pin_end = false;

  std::size_t particles() const { return static_cast<std::size_t>(count); }
  AttrSet attributes() const { return pin_start || pin_end ? AttrSet{Attr::Pinned} : AttrSet{}; }
  void masses(const SceneDesc& s, std::vector<double>& out) const;
  void place(PlaceContext& c) const;
};

}  // namespace partix
