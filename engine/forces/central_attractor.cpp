#include "partix/forces/central_attractor.hpp"

#include <cmath>

#include "partix/core/parallel.hpp"

namespace partix {

void CentralAttractor::accumulate(const ForceState& s, double* a) const {
  const std::size_t st = s.stride();
  const double eps2 = d_.softening * d_.softening;
  parallel_for(s.n(), kElementGrain, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      const double dx = s.x[i] - d_.center.x, dy = s.x[st + i] - d_.center.y, dz = s.x[2 * st + i] - d_.center.z;
      const double r2 = dx * dx + dy * dy + dz * dz + eps2;
      // A body exactly at an unsoftened centre feels no defined force; leave
      // it at zero rather than produce inf/NaN for the whole run.
      if (r2 == 0.0) continue;
      const double inv_r = 1.0 / std::sqrt(r2);
      const double f = -d_.gm * inv_r * inv_r * inv_r;
      a[i] += f * dx;
      a[st + i] += f * dy;
      a[2 * st + i] += f * dz;
    }
  });
}

double CentralAttractor::potential(const ForceState& s) const {
  const std::size_t st = s.stride();
  const double eps2 = d_.softening * d_.softening;
  return deterministic_sum(s.n(), [&](std::size_t i) {
    const double dx = s.x[i] - d_.center.x, dy = s.x[st + i] - d_.center.y, dz = s.x[2 * st + i] - d_.center.z;
    const double r2 = dx * dx + dy * dy + dz * dz + eps2;
    return r2 == 0.0 ? 0.0 : -d_.gm * s.mass(i) / std::sqrt(r2);
  });
}

}  // namespace partix
