#include "partix/forces/uniform_field.hpp"

#include "partix/core/parallel.hpp"
#include "partix/plugin/registry.hpp"

namespace partix {

void UniformField::accumulate(const ForceState& s, double* a) const {
  const std::size_t n = s.n();
  const std::size_t st = s.stride();
  const double g[3] = {d_.g.x, d_.g.y, d_.g.z};
  parallel_for(n, kElementGrain, [&](std::size_t b, std::size_t e) {
    for (int c = 0; c < 3; ++c) {
      double* ac = a + c * st;
      for (std::size_t i = b; i < e; ++i) ac[i] += g[c];
    }
  });
}

bool UniformField::particle_energies(const ForceState& s, double* e) const {
  const std::size_t st = s.stride();
  for (std::size_t i = 0; i < s.n(); ++i)
    e[i] -= s.mass(i) * (d_.g.x * s.x[i] + d_.g.y * s.x[st + i] + d_.g.z * s.x[2 * st + i]);
  return true;
}

double UniformField::potential(const ForceState& s) const {
  const std::size_t st = s.stride();
  return deterministic_sum(s.n(), [&](std::size_t i) {
    return -s.mass(i) * (d_.g.x * s.x[i] + d_.g.y * s.x[st + i] + d_.g.z * s.x[2 * st + i]);
  });
}

}  // namespace partix

namespace partix {

// A constant field does not depend on the state: its Jacobian is zero.
void UniformField::jacobian_product(const ForceState&, const double*, const double*, double*) const {}

}  // namespace partix

namespace partix {
std::unique_ptr<ForceKernel> UniformFieldDesc::build(BuildContext&) const {
  return std::make_unique<UniformField>(*this);
}
}  // namespace partix

PARTIX_PLUGIN(kernel_uniform_field) {
  using namespace partix;
  registry.kernels.add({.doc = {.name = "uniform",
                                .summary = "a uniform acceleration field g (gravity near a surface)",
                                .keys = {{"g", "[0, 0, -9.81]", "length/time^2", "the acceleration"}}},
                        .read = [](Keys& r, const SceneDesc&) -> ForceDesc {
                          return UniformFieldDesc{.g = r.vec3("g", UniformFieldDesc{}.g)};
                        }});
}
