#include "partix/forces/uniform_field.hpp"

#include "partix/core/parallel.hpp"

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
