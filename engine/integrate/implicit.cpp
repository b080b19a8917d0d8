#include "partix/integrate/implicit.hpp"

#include <cmath>
#include <string>

#include "partix/core/error.hpp"
#include "partix/core/parallel.hpp"
#include "partix/plugin/keys.hpp"
#include "plugin.hpp"
#include "vector_ops.hpp"

namespace partix {
using detail::at;
using detail::for_segments;
using detail::Lanes;
using detail::new_state_pass;
using detail::seg;
using detail::splat;

namespace {

enum Buf { kMass, kDv, kRhs, kR, kZ, kP, kQ, kUx, kUv, kXk, kVk, kAk, kDelta, kCount };

double dot(const double* a, const double* b, std::size_t len) {
  return deterministic_sum(len, [&](std::size_t i) { return a[i] * b[i]; });
}

double max_abs(const double* a, std::size_t len) {
  double m = 0.0;
  for (std::size_t i = 0; i < len; ++i) m = std::max(m, std::abs(a[i]));
  return m;
}

}  // namespace

void BackwardEuler::solve(Derivatives& d, const double* x, const double* v, double t, double h, const double* rhs,
                          double* u, std::size_t len) {
  double* m = ws_.get(kMass, len, kCount);
  double* r = ws_.get(kR, len, kCount);
  double* z = ws_.get(kZ, len, kCount);
  double* p = ws_.get(kP, len, kCount);
  double* q = ws_.get(kQ, len, kCount);
  double* ux = ws_.get(kUx, len, kCount);
  double* uv = ws_.get(kUv, len, kCount);
  // q = S M (p - h J_v p - h^2 J_x p): the Newton matrix in its symmetric
  // (force) form, filtered (Baraff & Witkin's modified CG: constrained
  // components never enter the search space).
  auto apply = [&](const double* in, double* out) {
    for_segments(len, [&](std::size_t b, Eigen::Index n) {
      seg(ux, b, n) = (h * h) * seg(in, b, n);
      seg(uv, b, n) = h * seg(in, b, n);
    });
    d.jacobian_product(x, v, t, ux, uv, out);
    for_segments(
        len, [&](std::size_t b, Eigen::Index n) { seg(out, b, n) = seg(m, b, n) * (seg(in, b, n) - seg(out, b, n)); });
    d.filter_constrained(out);
  };
  // r = S (M rhs - A u); the preconditioner is M itself (z = r / M), which
  // turns mass ratios into a well-scaled problem.
  apply(u, q);
  for_segments(len,
               [&](std::size_t b, Eigen::Index n) { seg(r, b, n) = seg(m, b, n) * seg(rhs, b, n) - seg(q, b, n); });
  d.filter_constrained(r);
  for_segments(len, [&](std::size_t b, Eigen::Index n) {
    seg(z, b, n) = seg(r, b, n) / seg(m, b, n);
    seg(p, b, n) = seg(z, b, n);
  });
  double rz = dot(r, z, len);
  const double stop = desc_.cg_tol * desc_.cg_tol * rz;
  const int limit = desc_.cg_max_iterations > 0 ? desc_.cg_max_iterations : static_cast<int>(len) + 100;
  for (int it = 0; it < limit; ++it) {
    if (!(rz > stop)) return;
    apply(p, q);
    const double pq = dot(p, q, len);
    if (!(pq > 0.0))
      throw SolverError(
          "backward-euler: the Newton matrix M - h K_v - h^2 K_x is not positive definite at t = " + format_number(t) +
          " (h = " + format_number(h) + "); a force's stiffness exceeds 1/h^2 in some direction: reduce dt");
    const double alpha = rz / pq;
    for_segments(len, [&](std::size_t b, Eigen::Index n) {
      seg(u, b, n) += alpha * seg(p, b, n);
      seg(r, b, n) -= alpha * seg(q, b, n);
      seg(z, b, n) = seg(r, b, n) / seg(m, b, n);
    });
    const double rz_new = dot(r, z, len);
    const double beta = rz_new / rz;
    rz = rz_new;
    for_segments(len, [&](std::size_t b, Eigen::Index n) { seg(p, b, n) = seg(z, b, n) + beta * seg(p, b, n); });
    ++counters_.cg_iterations;
  }
  // Exact arithmetic ends within `len` iterations; past the limit round-off
  // bounds the residual. The solve is kept, and counted.
  if (rz > stop) ++counters_.cg_unconverged;
}

StepResult BackwardEuler::step(PhaseSpace& s, bool a_valid, Derivatives& d, double t, double h) {
  const std::size_t len = s.len;
  double* m = ws_.get(kMass, len, kCount);
  double* dv = ws_.get(kDv, len, kCount);
  double* rhs = ws_.get(kRhs, len, kCount);
  double* zero = ws_.get(kUv, len, kCount);
  double* hv = ws_.get(kUx, len, kCount);
  double* jv = ws_.get(kQ, len, kCount);
  if (!a_valid) d.accelerations(s.x0, s.v0, t, s.a);
  d.masses(m);
  // Baraff & Witkin's right-hand side h (a0 + h J_x v0), linearised about
  // the current state.
  for_segments(len, [&](std::size_t b, Eigen::Index n) {
    seg(zero, b, n) = 0.0;
    seg(hv, b, n) = h * seg(s.v0, b, n);
    seg(dv, b, n) = 0.0;
  });
  d.jacobian_product(s.x0, s.v0, t, hv, zero, jv);
  for_segments(len, [&](std::size_t b, Eigen::Index n) { seg(rhs, b, n) = h * (seg(s.a, b, n) + seg(jv, b, n)); });
  solve(d, s.x0, s.v0, t, h, rhs, dv, len);
  ++counters_.newton_iterations;
  if (desc_.newton == NewtonMode::Full) newton(d, s, t, h);
  const Lanes hl = splat(h);
  new_state_pass(len, s.x != s.x0, [&](std::size_t i, auto put) {
    const Lanes v = at(s.v0, i) + at(dv, i);
    put(s.v + i, v);
    put(s.x + i, at(s.x0, i) + hl * v);
  });
  return {false, h, h};
}

void BackwardEuler::newton(Derivatives& d, const PhaseSpace& s, double t, double h) {
  // Newton on R(dv) = dv - h a(x0 + h (v0 + dv), v0 + dv), from the
  // linearised solution; each correction solves the same kind of system at
  // the current iterate.
  const std::size_t len = s.len;
  double* dv = ws_.get(kDv, len, kCount);
  double* rhs = ws_.get(kRhs, len, kCount);
  double* xk = ws_.get(kXk, len, kCount);
  double* vk = ws_.get(kVk, len, kCount);
  double* ak = ws_.get(kAk, len, kCount);
  double* delta = ws_.get(kDelta, len, kCount);
  for (int it = 1; it < desc_.newton_max_iterations; ++it) {
    for_segments(len, [&](std::size_t b, Eigen::Index n) {
      seg(vk, b, n) = seg(s.v0, b, n) + seg(dv, b, n);
      seg(xk, b, n) = seg(s.x0, b, n) + h * seg(vk, b, n);
    });
    d.accelerations(xk, vk, t + h, ak);
    for_segments(len, [&](std::size_t b, Eigen::Index n) {
      seg(rhs, b, n) = h * seg(ak, b, n) - seg(dv, b, n);
      seg(delta, b, n) = 0.0;
    });
    d.filter_constrained(rhs);
    solve(d, xk, vk, t + h, h, rhs, delta, len);
    ++counters_.newton_iterations;
    for_segments(len, [&](std::size_t b, Eigen::Index n) { seg(dv, b, n) += seg(delta, b, n); });
    // Converged when the correction is below tol of the velocity scale;
    // "<=" so a state at rest (all zero) converges at once.
    if (max_abs(delta, len) <= desc_.newton_tol * std::max(max_abs(vk, len), max_abs(dv, len))) return;
  }
  throw SolverError("backward-euler: Newton did not converge in " + std::to_string(desc_.newton_max_iterations) +
                    " iterations at t = " + format_number(t) + " (h = " + format_number(h) +
                    "); reduce dt, raise implicit.newton_max_iterations or use implicit.newton = \"linearised\"");
}

}  // namespace partix

PARTIX_PLUGIN(integrators_implicit) {
  using namespace partix;
  registry.integrators.add(detail::integrator_plugin(IntegratorFamily::Implicit, [](const IntegratorOptions& o) {
    return std::make_unique<BackwardEuler>(o.implicit);
  }));
}
