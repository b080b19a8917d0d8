#include "partix/integrate/block_leapfrog.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "partix/core/parallel.hpp"
#include "plugin.hpp"

namespace partix {

BlockLeapfrog::BlockLeapfrog(const BlockDesc& d) : d_(d) {
  if (!(d.eta > 0.0) || !std::isfinite(d.eta))
    throw std::invalid_argument("block-leapfrog: eta must be a finite number > 0, got " + std::to_string(d.eta));
  if (!(d.length >= 0.0) || !std::isfinite(d.length))
    throw std::invalid_argument("block-leapfrog: length must be a finite number >= 0, got " + std::to_string(d.length));
  if (d.max_level < 1 || d.max_level > 30)
    throw std::invalid_argument("block-leapfrog: max_level must be in 1..30, got " + std::to_string(d.max_level));
}

int BlockLeapfrog::level_for(double a_norm, double dt) const {
  // At rest, NaN (the system's finite check reports it), or no length (a
  // C++ host's default; scene files are refused without one): the whole step.
  if (!(a_norm > 0.0) || !(d_.length > 0.0)) return 0;
  const double h = std::sqrt(2.0 * d_.eta * d_.length / a_norm);
  if (h >= dt) return 0;
  // The smallest b with dt / 2^b <= h; log2 gives it up to rounding, the
  // two loops make it exact (ldexp is exact).
  int b = static_cast<int>(std::min(std::ceil(std::log2(dt / h)), static_cast<double>(d_.max_level)));
  while (b < d_.max_level && std::ldexp(dt, -b) > h) ++b;
  while (b > 0 && std::ldexp(dt, -(b - 1)) <= h) --b;
  return b;
}

StepResult BlockLeapfrog::step(PhaseSpace& s, bool a_valid, Derivatives& d, double t, double dt) {
  const std::size_t len = s.len, st = len / 3;
  const std::size_t n = d.particles() ? d.particles() : st;
  double *x = s.x, *v = s.v, *a = s.a;
  // Work in place on (x, v): the start is read once, here.
  if (x != s.x0) std::copy(s.x0, s.x0 + len, x);
  if (v != s.v0) std::copy(s.v0, s.v0 + len, v);
  if (!a_valid) {
    d.accelerations(x, v, t, a);
    counters_.particle_evaluations += static_cast<std::int64_t>(n);
  }
  const int L = d_.max_level;
  const std::int64_t total = std::int64_t{1} << L;
  auto ticks = [&](int b) { return total >> b; };
  auto norm = [&](std::size_t i) {
    return std::sqrt(a[i] * a[i] + a[st + i] * a[st + i] + a[2 * st + i] * a[2 * st + i]);
  };
  auto kick = [&](std::size_t i, double h) {
    for (int c = 0; c < 3; ++c) v[c * st + i] += h * a[c * st + i];
  };
  level_.resize(n);
  parallel_for(n, kElementGrain, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      level_[i] = static_cast<std::uint8_t>(level_for(norm(i), dt));
      kick(i, 0.5 * std::ldexp(dt, -level_[i]));  // every step opens at t
    }
  });
  std::vector<std::int64_t>& count = count_;
  count.assign(static_cast<std::size_t>(L) + 1, 0);
  for (std::size_t i = 0; i < n; ++i) ++count[level_[i]];
  std::int64_t T = 0;
  while (T < total) {
    // The next boundary of an occupied bin; the deepest one's grid holds
    // every other's, but a bin just emptied may leave T off a coarser grid.
    std::int64_t next = total;
    for (int b = 0; b <= L; ++b)
      if (count[static_cast<std::size_t>(b)]) next = std::min(next, (T / ticks(b) + 1) * ticks(b));
    // dt times a ratio of integers below 2^31: exact.
    const double h = dt * (static_cast<double>(next - T) / static_cast<double>(total));
    parallel_for(n, kElementGrain, [&](std::size_t b, std::size_t e) {
      for (int c = 0; c < 3; ++c)
        for (std::size_t i = b; i < e; ++i) x[c * st + i] += h * v[c * st + i];
    });
    T = next;
    const double tn = T == total ? t + dt : t + dt * (static_cast<double>(T) / static_cast<double>(total));
    active_.clear();
    for (std::size_t i = 0; i < n; ++i)
      if (T % ticks(level_[i]) == 0) active_.push_back(static_cast<std::uint32_t>(i));
    d.accelerations_of(x, v, tn, a, len, active_);
    counters_.particle_evaluations += static_cast<std::int64_t>(active_.size());
    ++counters_.substeps;
    const bool last = T == total;
    parallel_for(active_.size(), 256, [&](std::size_t b, std::size_t e) {
      for (std::size_t k = b; k < e; ++k) {
        const std::size_t i = active_[k];
        const int old = level_[i];
        kick(i, 0.5 * std::ldexp(dt, -old));  // closing
        if (last) continue;
        // Smaller steps start on any step end; a larger one only where its
        // grid meets T, one bin at a time.
        const int want = level_for(norm(i), dt);
        int nb = old;
        if (want > old)
          nb = want;
        else
          while (nb > want && T % ticks(nb - 1) == 0) --nb;
        level_[i] = static_cast<std::uint8_t>(nb);
        kick(i, 0.5 * std::ldexp(dt, -nb));  // opening
      }
    });
    if (!last) {
      std::fill(count.begin(), count.end(), 0);
      for (std::size_t i = 0; i < n; ++i) ++count[level_[i]];
    }
  }
  return {true, dt, dt};
}

}  // namespace partix

PARTIX_PLUGIN(integrators_block) {
  using namespace partix;
  registry.integrators.add(detail::integrator_plugin(
      IntegratorFamily::Fixed, [](const IntegratorOptions& o) { return std::make_unique<BlockLeapfrog>(o.block); }));
}
