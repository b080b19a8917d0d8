#include "partix/forces/drag.hpp"

#include <cmath>

#include "partix/core/parallel.hpp"

namespace partix {

void Drag::accumulate(const ForceState& s, double* a) const {
  const std::size_t st = s.stride();
  parallel_for(s.n(), kElementGrain, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      const double vx = s.v[i], vy = s.v[st + i], vz = s.v[2 * st + i];
      const double speed = std::sqrt(vx * vx + vy * vy + vz * vz);
      const double k = (d_.linear + d_.quadratic * speed) / s.mass(i);
      a[i] -= k * vx;
      a[st + i] -= k * vy;
      a[2 * st + i] -= k * vz;
    }
  });
}

}  // namespace partix
