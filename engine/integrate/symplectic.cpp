#include "partix/integrate/symplectic.hpp"

#include <cmath>

#include "plugin.hpp"
#include "vector_ops.hpp"

namespace partix {
using detail::at;
using detail::for_segments;
using detail::Lanes;
using detail::new_state_pass;
using detail::seg;
using detail::splat;

StepResult SemiImplicitEuler::step(PhaseSpace& s, bool a_valid, Derivatives& d, double t, double dt) {
  if (!a_valid) d.accelerations(s.x0, s.v0, t, s.a);
  const Lanes h = splat(dt);
  new_state_pass(s.len, s.x != s.x0, [&](std::size_t i, auto put) {
    const Lanes v = at(s.v0, i) + h * at(s.a, i);
    put(s.v + i, v);
    put(s.x + i, at(s.x0, i) + h * v);
  });
  return {false, dt, dt};
}

StepResult Leapfrog::step(PhaseSpace& s, bool a_valid, Derivatives& d, double t, double dt) {
  // The closing kick's accelerations are reused as the next opening kick's,
  // so a step costs one evaluation. With velocity-dependent forces (drag,
  // damping) they were taken at the half-step velocity: that is the usual
  // velocity-Verlet approximation, and why leapfrog is exactly symplectic
  // only for forces of position alone.
  if (!a_valid) d.accelerations(s.x0, s.v0, t, s.a);
  const double h2 = 0.5 * dt;
  const Lanes kick = splat(h2), drift = splat(dt);
  new_state_pass(s.len, s.x != s.x0, [&](std::size_t i, auto put) {
    const Lanes v = at(s.v0, i) + kick * at(s.a, i);
    put(s.v + i, v);
    put(s.x + i, at(s.x0, i) + drift * v);
  });
  d.accelerations(s.x, s.v, t + dt, s.a);
  for_segments(s.len, [&](std::size_t b, Eigen::Index m) { seg(s.v, b, m) += h2 * seg(s.a, b, m); });
  return {true, dt, dt};
}

StepResult Yoshida4::step(PhaseSpace& s, bool a_valid, Derivatives& d, double t, double dt) {
  const double w1 = 1.0 / (2.0 - std::cbrt(2.0));
  const double w0 = 1.0 - 2.0 * w1;
  const double w[3] = {w1, w0, w1};
  bool valid = a_valid;
  PhaseSpace sub = s;  // the first sub-step from the step's start, the others in place
  for (double wk : w) {
    valid = leapfrog_.step(sub, valid, d, t, wk * dt).a_valid;
    sub = s.in_place();
    t += wk * dt;
  }
  return {valid, dt, dt};
}

}  // namespace partix

PARTIX_PLUGIN(integrators_symplectic) {
  using namespace partix;
  using detail::integrator_plugin;
  registry.integrators.add(integrator_plugin(
      IntegratorFamily::Fixed, [](const IntegratorOptions&) { return std::make_unique<SemiImplicitEuler>(); }));
  registry.integrators.add(integrator_plugin(IntegratorFamily::Fixed,
                                             [](const IntegratorOptions&) { return std::make_unique<Leapfrog>(); }));
  registry.integrators.add(integrator_plugin(IntegratorFamily::Fixed,
                                             [](const IntegratorOptions&) { return std::make_unique<Yoshida4>(); }));
}
