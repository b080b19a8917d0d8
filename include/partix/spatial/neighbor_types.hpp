#pragma once
/// \file
/// Vocabulary shared by every neighbour structure (grid, k-d tree, Verlet
/// list) and by the brute-force reference the tests compare them against.
///
/// The neighbour relation, decided one way everywhere:
///  - j is a neighbour of i within r when j != i and d2 <= r*r, where
///    d = x_j - x_i (minimum image on periodic axes, see min_image) and
///    d2 = (dx*dx + dy*dy) + dz*dz, evaluated in exactly that order. A pair
///    at distance exactly r is therefore included. Coincident particles
///    (d2 = 0, j != i) are neighbours; a particle is never its own.
///  - the k nearest of i are the first k of all j != i ordered by (d2, j):
///    ties in distance go to the lower index. Fewer than k exist when the
///    system has fewer than k + 1 particles.
/// Visitors receive (j, dx, dy, dz, d2) with d pointing from i to j.
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "partix/core/vec3.hpp"

namespace partix {

/// Read-only view of 3-vector positions in the store's layout: component c
/// of particle i at x[c*stride + i]. Neighbour structures read positions
/// only through such views, never through a copy of the store.
struct PointsView {
  const double* x = nullptr;
  std::size_t stride = 0;
  std::size_t n = 0;
  double operator()(std::size_t i, int c) const { return x[static_cast<std::size_t>(c) * stride + i]; }
};

/// A box whose flagged axes wrap around (periodic boundary conditions).
/// Unflagged axes are open: lo/hi are ignored there.
struct PeriodicBox {
  Vec3 lo{};                                      ///< lower corner, length
  Vec3 hi{};                                      ///< upper corner, length (> lo on wrapped axes)
  std::array<bool, 3> wrap{false, false, false};  ///< which axes are periodic
  bool any() const { return wrap[0] || wrap[1] || wrap[2]; }
  double length(int c) const { return hi[c] - lo[c]; }
  bool operator==(const PeriodicBox&) const = default;
};

/// Minimum-image component: d shifted by a whole number of box lengths into
/// [-L/2, L/2] (an exact half length rounds to even multiples, as nearbyint
/// does, the same way in every structure and in the reference).
inline double min_image(double d, double length, double inv_length) {
  return d - length * std::nearbyint(d * inv_length);
}

/// Displacement x_j - x_i with the minimum image on wrapped axes, and its
/// squared length in the documented evaluation order.
struct Displacement {
  double dx = 0.0, dy = 0.0, dz = 0.0, d2 = 0.0;
};

[[gnu::always_inline]] inline Displacement displacement(const PointsView& p, std::size_t i, std::size_t j,
                                                        const PeriodicBox& box) {
  double d[3];
  for (int c = 0; c < 3; ++c) {
    d[c] = p(j, c) - p(i, c);
    if (box.wrap[c]) d[c] = min_image(d[c], box.length(c), 1.0 / box.length(c));
  }
  return {d[0], d[1], d[2], (d[0] * d[0] + d[1] * d[1]) + d[2] * d[2]};
}

/// A box's lengths and their inverses, taken once before a loop over many
/// pairs (the same bits as displacement() with the box itself).
struct BoxImage {
  double length[3], inv_length[3];
  bool wrap[3];
  explicit BoxImage(const PeriodicBox& b) {
    for (int c = 0; c < 3; ++c) {
      wrap[c] = b.wrap[c];
      length[c] = b.length(c);
      inv_length[c] = wrap[c] ? 1.0 / length[c] : 0.0;
    }
  }
};

[[gnu::always_inline]] inline Displacement displacement(const PointsView& p, std::size_t i, std::size_t j,
                                                        const BoxImage& box) {
  double d[3];
  for (int c = 0; c < 3; ++c) {
    d[c] = p(j, c) - p(i, c);
    if (box.wrap[c]) d[c] = min_image(d[c], box.length[c], box.inv_length[c]);
  }
  return {d[0], d[1], d[2], (d[0] * d[0] + d[1] * d[1]) + d[2] * d[2]};
}

/// Which structure answers the queries. Auto: the k-d tree when some kernel
/// asks for k nearest, the grid otherwise.
enum class NeighborMethod : std::uint8_t { Auto, Grid, KdTree };

constexpr std::string_view method_name(NeighborMethod m) {
  return m == NeighborMethod::Grid ? "grid" : m == NeighborMethod::KdTree ? "kdtree" : "auto";
}

/// What one kernel asks of neighbour search (part of KernelNeeds). A kernel
/// with radius 0 and k 0 needs none.
struct NeighborNeeds {
  double radius = 0.0;  ///< largest radius it will query, length (0: none)
  int k = 0;            ///< largest k of its k-nearest queries (0: none)
  PeriodicBox box{};    ///< periodic axes of its world
  bool active() const { return radius > 0.0 || k > 0; }
};

/// Scene-level choices (SystemDesc::neighbors; keys in [simulation]).
struct NeighborDesc {
  NeighborMethod method = NeighborMethod::Auto;  ///< grid, kdtree, or auto
  std::int64_t reorder_every = 100;              ///< steps between reorderings of the store into cell order (0: never)
  double skin = 0.0;                             ///< length added to the search radius; see above
  bool verlet_list = false;                      ///< cache candidate lists (needs skin > 0, grid only)
};

}  // namespace partix
