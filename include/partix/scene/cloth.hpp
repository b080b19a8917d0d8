#pragma once
#include <optional>
#include <string_view>
#include <vector>

#include "partix/core/vec3.hpp"
#include "partix/plugin/descs.hpp"

namespace partix {

/// A square cloth in the plane z = origin.z: count x count particles on a
/// grid of side `size` from origin along +x and +y, with structural springs
/// (grid neighbours), shear springs (diagonals) and bending springs (every
/// second particle along x and y), all resting at their initial lengths.
/// Pinned at the two corners of the far (+y) edge.
struct ClothDesc {
  static constexpr std::string_view kType = "cloth";
  int count = 20;                ///< particles per side, >= 2
  double size = 1.0;             ///< side length, length
  Vec3 origin{0.0, 0.0, 0.0};    ///< corner particle (0, 0)
  std::optional<double> mass{};  ///< per particle; unset: the uniform mass
  double stiffness = 1e3;        ///< structural ks, force / length
  double shear_stiffness = 1e2;  ///< diagonal springs, force / length
  double bend_stiffness = 1e1;   ///< bending springs, force / length
  double damping = 0.0;          ///< kd of every spring, force * time / length
  bool pin_corners = true;       ///< pin the corners (0, count-1) and (count-1, count-1)

  std::size_t particles() const { return static_cast<std::size_t>(count) * static_cast<std::size_t>(count); }
  AttrSet attributes() const { return pin_corners ? AttrSet{Attr::Pinned} : AttrSet{}; }
  void masses(const SceneDesc& s, std::vector<double>& out) const;
  void place(PlaceContext& c) const;
};

}  // namespace partix
