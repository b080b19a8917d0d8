#include "partix/forces/drag.hpp"

#include <cmath>

#include "partix/core/parallel.hpp"
#include "partix/plugin/registry.hpp"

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

namespace partix {

// a = -(k1 + k2|v|) v / m, so da/dv = -[(k1 + k2|v|) I + k2 v v^T / |v|] / m
// (symmetric, negative definite) and da/dx = 0.
void Drag::jacobian_product(const ForceState& s, const double*, const double* uv, double* out) const {
  const std::size_t st = s.stride();
  parallel_for(s.n(), kElementGrain, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      const double v[3] = {s.v[i], s.v[st + i], s.v[2 * st + i]};
      const double u[3] = {uv[i], uv[st + i], uv[2 * st + i]};
      const double speed = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
      const double inv_m = 1.0 / s.mass(i);
      const double along = speed > 0.0 ? d_.quadratic * (v[0] * u[0] + v[1] * u[1] + v[2] * u[2]) / speed : 0.0;
      for (int c = 0; c < 3; ++c) out[c * st + i] -= inv_m * ((d_.linear + d_.quadratic * speed) * u[c] + along * v[c]);
    }
  });
}

}  // namespace partix

namespace partix {
std::unique_ptr<ForceKernel> DragDesc::build(BuildContext&) const { return std::make_unique<Drag>(*this); }
}  // namespace partix

PARTIX_PLUGIN(kernel_drag) {
  using namespace partix;
  registry.kernels.add(
      {.doc = {.name = "drag",
               .summary = "linear and quadratic drag against a fluid at rest: F = -(k1 + k2 |v|) v",
               .keys = {{"linear", "0", "mass/time", "k1, >= 0"}, {"quadratic", "0", "mass/length", "k2, >= 0"}}},
       .read = [](Keys& r, const SceneDesc&) -> ForceDesc {
         DragDesc d;
         d.linear = r.number("linear", d.linear, kNonNegative);
         d.quadratic = r.number("quadratic", d.quadratic, kNonNegative);
         return d;
       }});
}
