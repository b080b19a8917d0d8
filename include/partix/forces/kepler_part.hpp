#pragma once
/// \file
/// What a kernel tells a Wisdom-Holman map about itself (a plain struct, so
/// that kernels and integrators share it without knowing each other).
#include <array>

namespace partix {

/// The part of the forces that a Wisdom-Holman map solves exactly: the
/// unsoftened Newtonian pull of the particles on one another (G), or of one
/// fixed point mass (GM at a centre). Zero: the forces have no such part.
struct KeplerPart {
  double G = 0.0;         ///< pair gravity among the particles, G
  double fixed_gm = 0.0;  ///< a fixed point mass, G M
  std::array<double, 3> centre{};
  bool any() const { return G > 0.0 || fixed_gm > 0.0; }
};

}  // namespace partix
