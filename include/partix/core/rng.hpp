#pragma once
/// \file
/// Counter-based random numbers: a value is a pure function of (seed,
/// stream, counter), so emitters, generators and noise give the same
/// numbers whatever the thread count and whatever order particles are
/// filled in. The generator is Random123's Philox4x64-10 (Salmon et al.,
/// SC'11; the one HOOMD-blue uses), keyed by (seed, stream) with the
/// counter (a particle id or index) in the first counter word and the draw
/// number in the last.
#include <Random123/philox.h>

#include <array>
#include <cmath>
#include <cstdint>

namespace partix {

/// Who draws: the high byte of a stream, so that subsystems keyed by the
/// same seed and counter (a particle id) never share numbers.
enum class RngDomain : std::uint8_t { Test = 0, Generator = 1, Emitter = 2, Noise = 3, Fill = 4 };

/// A stream of `domain`: `index` is the subsystem's own (a generator's
/// position in the scene, an emitter's, a step number).
constexpr std::uint64_t rng_stream(RngDomain domain, std::uint64_t index) {
  return (static_cast<std::uint64_t>(domain) << 56) | (index & ((std::uint64_t{1} << 56) - 1));
}

class CounterRng {
 public:
  CounterRng(std::uint64_t seed, std::uint64_t stream, std::uint64_t counter)
      : key_{{seed, stream}}, ctr_{{counter, 0, 0, 0}} {}
  /// 64 random bits; four per Philox block.
  std::uint64_t next_u64() {
    if (used_ == 4) refill();
    return block_.v[used_++];
  }
  /// Uniform in [0, 1), 53 random bits.
  double uniform() { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Standard normal by Box-Muller; both normals of a pair are used.
  double normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = 1.0 - uniform();  // in (0, 1]: the log is finite
    const double u2 = uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(6.283185307179586 * u2);
    has_spare_ = true;
    return r * std::cos(6.283185307179586 * u2);
  }

 private:
  using Philox = r123::Philox4x64;
  void refill() {
    block_ = Philox()(ctr_, key_);
    ctr_.v[3] += 1;
    used_ = 0;
  }
  Philox::key_type key_;
  Philox::ctr_type ctr_;
  Philox::ctr_type block_{};
  int used_ = 4;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

/// The generator plug-ins and kernels draw from (one name to change).
using Rng = CounterRng;

}  // namespace partix
