#pragma once
/// \file
/// Counter-based random numbers: a value is a pure function of (seed, stream,
/// counter), so emitters and generators give the same numbers whatever the
/// thread count and whatever order particles are filled in.
#include <cmath>
#include <cstdint>

namespace partix {

constexpr std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

class CounterRng {
 public:
  constexpr CounterRng(std::uint64_t seed, std::uint64_t stream, std::uint64_t counter)
      : state_(splitmix64(splitmix64(seed ^ 0x5851F42D4C957F2Dull) ^ stream) ^ splitmix64(counter)) {}
  constexpr std::uint64_t next_u64() {
    state_ += 0x9E3779B97F4A7C15ull;
    return splitmix64(state_);
  }
  /// Uniform in [0, 1).
  constexpr double uniform() { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Standard normal by Box-Muller (one value per call: simple and exact).
  double normal() {
    const double u1 = 1.0 - uniform();
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }

 private:
  std::uint64_t state_;
};

/// The generator plug-ins and kernels draw from (one name to change).
using Rng = CounterRng;

}  // namespace partix
