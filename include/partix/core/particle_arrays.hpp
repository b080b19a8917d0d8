#pragma once
/// \file
/// Particles in bulk from a host's arrays: one span per component, all of
/// the same length. Empty optional spans leave the store's zero-fill (or,
/// for mass, the uniform mass).
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "partix/core/attributes.hpp"

namespace partix {

struct ParticleArrays {
  std::span<const double> x{}, y{}, z{};     ///< positions, required
  std::span<const double> vx{}, vy{}, vz{};  ///< velocities; empty: at rest
  std::span<const double> mass{};            ///< needs the store's mass array; empty: the uniform mass
  std::span<const double> radius{};          ///< needs radii
  std::span<const std::uint8_t> pinned{};
  /// Other 1-component f64 attributes (a host's own included), by id.
  std::vector<std::pair<Attr, std::span<const double>>> scalars{};
  std::size_t size() const { return x.size(); }
};

}  // namespace partix
