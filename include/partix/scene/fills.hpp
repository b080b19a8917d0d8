#pragma once
/// \file
/// Per-particle attribute values drawn for the particles a generator, an
/// emitter or a body places: a constant, a list cycled by particle index
/// (`charge = [1, -1]`: a neutral mix), or a distribution (uniform, normal,
/// log-normal, optionally clipped). Scenes give them in a `set` table:
///   [[generators]] ... set = { radius = { distribution = "uniform", min = 0.9e-3, max = 1.1e-3 }, charge = 1.0 }
/// Random values are a pure function of (seed, stream, particle index or
/// id), so they do not depend on the thread count.
#include <cstdint>
#include <limits>
#include <vector>

#include "partix/core/attributes.hpp"

namespace partix {

class ParticleStore;
class Keys;

enum class FillKind : std::uint8_t { Constant, Cycle, Uniform, Normal, LogNormal };

struct AttributeFill {
  Attr attr = Attr::Radius;
  FillKind kind = FillKind::Constant;
  std::vector<double> values{};  ///< Constant: one value; Cycle: the list
  double a = 0.0;                ///< Uniform: min; Normal: mean; LogNormal: median
  double b = 0.0;                ///< Uniform: max; Normal: standard deviation; LogNormal: sigma of ln
  double lo = -std::numeric_limits<double>::infinity();  ///< random kinds: resampled until in [lo, hi]
  double hi = std::numeric_limits<double>::infinity();

  static AttributeFill constant(Attr a, double v) { return {.attr = a, .kind = FillKind::Constant, .values = {v}}; }
  static AttributeFill cycle(Attr a, std::vector<double> v) {
    return {.attr = a, .kind = FillKind::Cycle, .values = std::move(v)};
  }
  static AttributeFill uniform(Attr a, double min, double max) {
    return {.attr = a, .kind = FillKind::Uniform, .a = min, .b = max};
  }
  /// The value for particle `index` (its position in the placed range, or an
  /// emitted particle's id) drawn from stream `stream`.
  double value(std::uint64_t seed, std::uint64_t stream, std::uint64_t index) const;
  /// The smallest and largest values it can give (for time-step and
  /// neighbour-radius bounds before any particle exists).
  double min_value() const;
  double max_value() const;
};

/// Writes the fills into particles [first, first + count) of the store.
void apply_fills(const std::vector<AttributeFill>& fills, ParticleStore& store, std::size_t first, std::size_t count,
                 std::uint64_t seed, std::uint64_t stream);

/// Reads a `set` table (absent: none): each key an attribute name; the
/// value a number, an array of numbers, or a table with `distribution`.
/// Only 1-component f64 attributes a scene may give per particle are
/// accepted (mass, radius, and those kernels register).
std::vector<AttributeFill> read_fills(Keys& table);

}  // namespace partix
