#include "partix/integrate/symplectic.hpp"

#include <cmath>

#include "vector_ops.hpp"

namespace partix {
using detail::for_segments;
using detail::seg;

StepResult SemiImplicitEuler::step(PhaseSpace& s, bool a_valid, Derivatives& d, double t, double dt) {
  if (!a_valid) d.accelerations(s.x, s.v, t, s.a);
  for_segments(s.len, [&](std::size_t b, Eigen::Index m) {
    seg(s.v, b, m) += dt * seg(s.a, b, m);
    seg(s.x, b, m) += dt * seg(s.v, b, m);
  });
  return {false, dt, dt};
}

StepResult Leapfrog::step(PhaseSpace& s, bool a_valid, Derivatives& d, double t, double dt) {
  // The closing kick's accelerations are reused as the next opening kick's,
  // so a step costs one evaluation. With velocity-dependent forces (drag,
  // damping) they were taken at the half-step velocity: that is the usual
  // velocity-Verlet approximation, and why leapfrog is exactly symplectic
  // only for forces of position alone.
  if (!a_valid) d.accelerations(s.x, s.v, t, s.a);
  const double h2 = 0.5 * dt;
  for_segments(s.len, [&](std::size_t b, Eigen::Index m) {
    seg(s.v, b, m) += h2 * seg(s.a, b, m);
    seg(s.x, b, m) += dt * seg(s.v, b, m);
  });
  d.accelerations(s.x, s.v, t + dt, s.a);
  for_segments(s.len, [&](std::size_t b, Eigen::Index m) { seg(s.v, b, m) += h2 * seg(s.a, b, m); });
  return {true, dt, dt};
}

}  // namespace partix

namespace partix {

StepResult Yoshida4::step(PhaseSpace& s, bool a_valid, Derivatives& d, double t, double dt) {
  const double w1 = 1.0 / (2.0 - std::cbrt(2.0));
  const double w0 = 1.0 - 2.0 * w1;
  const double w[3] = {w1, w0, w1};
  bool valid = a_valid;
  for (double wk : w) {
    valid = leapfrog_.step(s, valid, d, t, wk * dt).a_valid;
    t += wk * dt;
  }
  return {valid, dt, dt};
}

}  // namespace partix
