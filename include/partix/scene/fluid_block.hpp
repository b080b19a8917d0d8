#pragma once
#include <array>
#include <cstdint>
#include <string_view>
#include <vector>

#include "partix/core/vec3.hpp"
#include "partix/plugin/descs.hpp"

namespace partix {

/// A block of liquid: particles on a simple cubic lattice filling the box
/// [min, max], the first site half a spacing inside each face (so that
/// blocks side by side continue the lattice), each of mass
/// density * spacing^3 when density is given, so that the block holds the
/// mass of the liquid it stands for.
struct FluidBlockDesc {
  static constexpr std::string_view kType = "fluid_block";
  Vec3 min{0.0, 0.0, 0.0};
  Vec3 max{1.0, 1.0, 1.0};
  double spacing = 0.1;
  double density = 0.0;  ///< > 0: per-particle mass density * spacing^3 (else the uniform mass)
  Vec3 velocity{};
  std::array<std::int64_t, 3> counts() const;
  std::size_t particles() const {
    const auto c = counts();
    return static_cast<std::size_t>(c[0]) * static_cast<std::size_t>(c[1]) * static_cast<std::size_t>(c[2]);
  }
  AttrSet attributes() const { return density > 0.0 ? AttrSet{Attr::Mass} : AttrSet{}; }
  void masses(const SceneDesc& s, std::vector<double>& out) const;
  void place(PlaceContext& c) const;
};

}  // namespace partix
