#pragma once
#include <array>
#include <cstdint>
#include <string_view>
#include <vector>

#include "partix/core/vec3.hpp"
#include "partix/plugin/descs.hpp"

namespace partix {

/// Grains on a simple cubic lattice, so that none overlaps at the start
/// (a pour, a packing): counts[0] x counts[1] x counts[2] sites from min
/// with the given spacing, each moved per axis by up to jitter times half
/// the free gap (spacing - 2 radius_max), with radii drawn uniformly from [radius_min, radius_max] (or the
/// scene's uniform radius) and density setting each mass when given.
struct GrainLatticeDesc {
  static constexpr std::string_view kType = "grain_lattice";
  std::array<std::int64_t, 3> counts{10, 10, 10};
  Vec3 min{0.0, 0.0, 0.0};
  double spacing = 1.0;
  double jitter = 0.0;      ///< in [0, 1): fraction of the free gap
  double radius_min = 0.0;  ///< 0: the scene's [particles] radius
  double radius_max = 0.0;
  double density = 0.0;  ///< > 0: mass = density 4/3 pi r^3 (needs masses)
  Vec3 velocity{};
  std::size_t particles() const {
    return static_cast<std::size_t>(counts[0]) * static_cast<std::size_t>(counts[1]) *
           static_cast<std::size_t>(counts[2]);
  }
  AttrSet attributes() const {
    AttrSet a{Attr::Radius};
    if (density > 0.0) a.insert(Attr::Mass);
    return a;
  }
  void masses(const SceneDesc& s, std::vector<double>& out) const;
  void place(PlaceContext& c) const;
};

}  // namespace partix
