#include "partix/integrate/boris.hpp"

#include <cstddef>

#include "partix/core/parallel.hpp"
#include "plugin.hpp"

namespace partix {

StepResult Boris::step(PhaseSpace& s, bool /*a_valid*/, Derivatives& d, double t, double dt) {
  const double h2 = 0.5 * dt;
  const std::size_t len = s.len, stride = len / 3;
  // Drift to the half step: x and v may alias x0 and v0, element by element.
  parallel_for(len, kElementGrain, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      const double v = s.v0[i];
      s.x[i] = s.x0[i] + h2 * v;
      s.v[i] = v;
    }
  });
  omega_.resize(len);
  const bool magnetic = d.split_magnetic(s.x, s.v, t + h2, s.a, omega_.data());
  const double* w = omega_.data();
  parallel_for(stride, kElementGrain, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      double v[3];
      for (int c = 0; c < 3; ++c) v[c] = s.v[c * stride + i] + h2 * s.a[c * stride + i];
      if (magnetic) {
        const double tx = h2 * w[i], ty = h2 * w[stride + i], tz = h2 * w[2 * stride + i];
        const double t2 = tx * tx + ty * ty + tz * tz;
        if (t2 > 0.0) {
          const double f = 2.0 / (1.0 + t2);
          // v' = v- + v- x t, v+ = v- + f v' x t (f t is Boris's s).
          const double px = v[0] + (v[1] * tz - v[2] * ty);
          const double py = v[1] + (v[2] * tx - v[0] * tz);
          const double pz = v[2] + (v[0] * ty - v[1] * tx);
          v[0] += f * (py * tz - pz * ty);
          v[1] += f * (pz * tx - px * tz);
          v[2] += f * (px * ty - py * tx);
        }
      }
      for (int c = 0; c < 3; ++c) {
        const double vn = v[c] + h2 * s.a[c * stride + i];
        s.v[c * stride + i] = vn;
        s.x[c * stride + i] += h2 * vn;
      }
    }
  });
  // s.a belongs to the half step, not to the new state.
  return {false, dt, dt};
}

}  // namespace partix

PARTIX_PLUGIN(integrator_boris) {
  using namespace partix;
  registry.integrators.add(detail::integrator_plugin(
      IntegratorFamily::Fixed, [](const IntegratorOptions&) { return std::make_unique<Boris>(); }));
}
