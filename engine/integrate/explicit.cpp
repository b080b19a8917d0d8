#include "partix/integrate/explicit.hpp"

#include "plugin.hpp"
#include "vector_ops.hpp"

namespace partix {
using detail::at;
using detail::for_segments;
using detail::Lanes;
using detail::new_state_pass;
using detail::seg;
using detail::splat;

StepResult ForwardEuler::step(PhaseSpace& s, bool a_valid, Derivatives& d, double t, double dt) {
  if (!a_valid) d.accelerations(s.x0, s.v0, t, s.a);
  const Lanes h = splat(dt);
  new_state_pass(s.len, s.x != s.x0, [&](std::size_t i, auto put) {
    put(s.x + i, at(s.x0, i) + h * at(s.v0, i));
    put(s.v + i, at(s.v0, i) + h * at(s.a, i));
  });
  return {false, dt, dt};
}

StepResult Midpoint::step(PhaseSpace& s, bool a_valid, Derivatives& d, double t, double dt) {
  double* xm = ws_.get(0, s.len, 3);
  double* vm = ws_.get(1, s.len, 3);
  double* am = ws_.get(2, s.len, 3);
  if (!a_valid) d.accelerations(s.x0, s.v0, t, s.a);
  const double h2 = 0.5 * dt;
  for_segments(s.len, [&](std::size_t b, Eigen::Index m) {
    seg(xm, b, m) = seg(s.x0, b, m) + h2 * seg(s.v0, b, m);
    seg(vm, b, m) = seg(s.v0, b, m) + h2 * seg(s.a, b, m);
  });
  d.accelerations(xm, vm, t + h2, am);
  const Lanes h = splat(dt);
  new_state_pass(s.len, s.x != s.x0, [&](std::size_t i, auto put) {
    put(s.x + i, at(s.x0, i) + h * at(vm, i));
    put(s.v + i, at(s.v0, i) + h * at(am, i));
  });
  return {false, dt, dt};
}

StepResult Rk4::step(PhaseSpace& s, bool a_valid, Derivatives& d, double t, double dt) {
  // sx, sv accumulate the weighted stage derivatives; (xk, vk, ak) is the
  // current stage. Five vectors instead of eight: stages are consumed as
  // soon as the next one is formed.
  double* sx = ws_.get(0, s.len, 5);
  double* sv = ws_.get(1, s.len, 5);
  double* xk = ws_.get(2, s.len, 5);
  double* vk = ws_.get(3, s.len, 5);
  double* ak = ws_.get(4, s.len, 5);
  if (!a_valid) d.accelerations(s.x0, s.v0, t, s.a);
  const double h2 = 0.5 * dt;
  for_segments(s.len, [&](std::size_t b, Eigen::Index m) {
    seg(sx, b, m) = seg(s.v0, b, m);
    seg(sv, b, m) = seg(s.a, b, m);
    seg(xk, b, m) = seg(s.x0, b, m) + h2 * seg(s.v0, b, m);
    seg(vk, b, m) = seg(s.v0, b, m) + h2 * seg(s.a, b, m);
  });
  // Stages 2 and 3: derivative at the half step, then the next half-step
  // state from it. Stage 4 is a full step from stage 3.
  const double stage_h[2] = {h2, dt};
  for (int k = 0; k < 2; ++k) {
    d.accelerations(xk, vk, t + h2, ak);
    const double h = stage_h[k];
    for_segments(s.len, [&](std::size_t b, Eigen::Index m) {
      seg(sx, b, m) += 2.0 * seg(vk, b, m);
      seg(sv, b, m) += 2.0 * seg(ak, b, m);
      seg(xk, b, m) = seg(s.x0, b, m) + h * seg(vk, b, m);
      seg(vk, b, m) = seg(s.v0, b, m) + h * seg(ak, b, m);
    });
  }
  d.accelerations(xk, vk, t + dt, ak);
  const Lanes h6 = splat(dt / 6.0);
  new_state_pass(s.len, s.x != s.x0, [&](std::size_t i, auto put) {
    put(s.x + i, at(s.x0, i) + h6 * (at(sx, i) + at(vk, i)));
    put(s.v + i, at(s.v0, i) + h6 * (at(sv, i) + at(ak, i)));
  });
  return {false, dt, dt};
}

}  // namespace partix

PARTIX_PLUGIN(integrators_explicit) {
  using namespace partix;
  using detail::integrator_plugin;
  registry.integrators.add(integrator_plugin(
      IntegratorFamily::Fixed, [](const IntegratorOptions&) { return std::make_unique<ForwardEuler>(); }));
  registry.integrators.add(integrator_plugin(IntegratorFamily::Fixed,
                                             [](const IntegratorOptions&) { return std::make_unique<Midpoint>(); }));
  registry.integrators.add(
      integrator_plugin(IntegratorFamily::Fixed, [](const IntegratorOptions&) { return std::make_unique<Rk4>(); }));
}
