#pragma once
// Point sets for the neighbour-search tests and benchmarks, in the store's
// SoA layout (3 blocks of `stride` doubles).
#include <cmath>
#include <cstdint>
#include <vector>

#include "partix/core/rng.hpp"
#include "partix/spatial/neighbor_types.hpp"

namespace partix::test {

struct Points {
  std::vector<double> x;
  std::size_t n = 0;
  PointsView view() const { return {x.data(), n, n}; }
  void set(std::size_t i, double a, double b, double c) {
    x[i] = a;
    x[n + i] = b;
    x[2 * n + i] = c;
  }
};

inline Points make_points(std::size_t n) { return {std::vector<double>(3 * n, 0.0), n}; }

// Uniform in [lo, lo + side)^3.
inline Points uniform_cube(std::size_t n, std::uint64_t seed, double side = 1.0, double lo = 0.0) {
  Points p = make_points(n);
  for (std::size_t i = 0; i < n; ++i) {
    CounterRng r(seed, 0, i);
    const double a = r.uniform(), b = r.uniform(), c = r.uniform();
    p.set(i, lo + side * a, lo + side * b, lo + side * c);
  }
  return p;
}

// Plummer sphere of scale radius a: density ~ (1 + r^2/a^2)^(-5/2), a
// dense core with long tails (radii cut at 100 a so one draw cannot make
// the box astronomically large).
inline Points plummer(std::size_t n, std::uint64_t seed, double a = 1.0) {
  Points p = make_points(n);
  for (std::size_t i = 0; i < n; ++i) {
    CounterRng r(seed, 1, i);
    double rad;
    do {
      const double u = r.uniform();
      rad = a / std::sqrt(std::pow(u, -2.0 / 3.0) - 1.0);
    } while (!(rad < 100.0 * a));
    const double cz = r.uniform(-1.0, 1.0), phi = 6.283185307179586 * r.uniform();
    const double s = std::sqrt(1.0 - cz * cz);
    p.set(i, rad * s * std::cos(phi), rad * s * std::sin(phi), rad * cz);
  }
  return p;
}

// Radius for a mean of `mean` neighbours among n uniform points in a unit cube.
inline double radius_for_mean(std::size_t n, double mean) {
  return std::cbrt(3.0 * mean / (4.0 * 3.141592653589793 * static_cast<double>(n)));
}

}  // namespace partix::test
