#pragma once
/// \file
/// Implicit family: backward Euler for stiff systems, after Baraff & Witkin
/// (1998). The step solves
///   (M - h K_v - h^2 K_x) dv = h (f0 + h K_x v0),  v1 = v0 + dv, x1 = x0 + h v1,
/// with K_x = df/dx, K_v = df/dv supplied matrix-free by the force kernels,
/// by conjugate gradient preconditioned with M and filtered so pinned
/// particles stay constrained. Linearised mode makes that one solve (exact
/// for linear forces); full mode then iterates Newton on the exact residual
/// dv - h a(x0 + h (v0 + dv), v0 + dv) = 0 to a tolerance.
#include "partix/integrate/integrator.hpp"
#include "partix/integrate/options.hpp"
#include "partix/integrate/workspace.hpp"

namespace partix {

class BackwardEuler final : public Integrator {
 public:
  explicit BackwardEuler(const ImplicitDesc& d) : desc_(d) {}
  std::string_view name() const override { return "backward-euler"; }
  std::string_view doc() const override {
    return "backward (implicit) Euler, Newton + conjugate gradient on kernel Jacobians; order 1, L-stable";
  }
  int order() const override { return 1; }
  StepResult step(PhaseSpace& s, bool a_valid, Derivatives& d, double t, double dt) override;
  bool needs_jacobian() const override { return true; }
  StepCounters counters() const override { return counters_; }

 private:
  /// Solves (I - h J_v - h^2 J_x) u = rhs at the state (x, v, t), in the
  /// symmetric form multiplied by M. u holds the initial guess on entry.
  void solve(Derivatives& d, const double* x, const double* v, double t, double h, const double* rhs, double* u,
             std::size_t len);
  /// Full mode: Newton corrections until the tolerance is met.
  void newton(Derivatives& d, const PhaseSpace& s, double t, double h);
  ImplicitDesc desc_;
  Workspace ws_;
  StepCounters counters_{};
};

}  // namespace partix
