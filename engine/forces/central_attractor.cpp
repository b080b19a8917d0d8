#include "partix/forces/central_attractor.hpp"

#include <cmath>

#include "partix/core/parallel.hpp"
#include "partix/plugin/registry.hpp"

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

bool CentralAttractor::particle_energies(const ForceState& s, double* e) const {
  const std::size_t st = s.stride();
  const double eps2 = d_.softening * d_.softening;
  for (std::size_t i = 0; i < s.n(); ++i) {
    const double dx = s.x[i] - d_.center.x, dy = s.x[st + i] - d_.center.y, dz = s.x[2 * st + i] - d_.center.z;
    const double r2 = dx * dx + dy * dy + dz * dz + eps2;
    if (r2 > 0.0) e[i] -= d_.gm * s.mass(i) / std::sqrt(r2);
  }
  return true;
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

namespace partix {

// da/dx = -GM [I / s^3 - 3 r r^T / s^5], s^2 = |r|^2 + eps^2 (symmetric;
// its radial eigenvalue +2GM/r^3 is why backward Euler on an orbit needs
// h^2 * 2GM/r^3 < 1 for the Newton matrix to stay positive definite).
void CentralAttractor::jacobian_product(const ForceState& s, const double* ux, const double*, double* out) const {
  const std::size_t st = s.stride();
  const double eps2 = d_.softening * d_.softening;
  parallel_for(s.n(), kElementGrain, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      const double r[3] = {s.x[i] - d_.center.x, s.x[st + i] - d_.center.y, s.x[2 * st + i] - d_.center.z};
      const double s2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2] + eps2;
      if (s2 == 0.0) continue;  // as in accumulate: no force, no derivative
      const double inv_s = 1.0 / std::sqrt(s2);
      const double inv_s3 = inv_s * inv_s * inv_s;
      const double u[3] = {ux[i], ux[st + i], ux[2 * st + i]};
      const double ru = (r[0] * u[0] + r[1] * u[1] + r[2] * u[2]) * 3.0 * inv_s * inv_s;
      for (int c = 0; c < 3; ++c) out[c * st + i] -= d_.gm * inv_s3 * (u[c] - ru * r[c]);
    }
  });
}

}  // namespace partix

namespace partix {
std::unique_ptr<ForceKernel> CentralAttractorDesc::build(BuildContext&) const {
  return std::make_unique<CentralAttractor>(*this);
}
}  // namespace partix

PARTIX_PLUGIN(kernel_central_attractor) {
  using namespace partix;
  registry.kernels.add({.doc = {.name = "central",
                                .summary = "a fixed point mass: a = -GM r / (|r|^2 + eps^2)^(3/2)",
                                .keys = {{"gm", "required", "length^3/time^2", "G M, > 0"},
                                         {"center", "[0, 0, 0]", "length", "position of the point mass"},
                                         {"softening", "0", "length", "Plummer softening (0: exact Kepler), >= 0"}}},
                        .read = [](Keys& r, const SceneDesc&) -> ForceDesc {
                          CentralAttractorDesc d;
                          d.gm = r.require_number("gm", kPositive);
                          d.center = r.vec3("center", d.center);
                          d.softening = r.number("softening", d.softening, kNonNegative);
                          return d;
                        }});
}
