#pragma once
/// \file
/// Explicit Runge-Kutta family: forward Euler, explicit midpoint, RK4.
#include "partix/integrate/integrator.hpp"
#include "partix/integrate/workspace.hpp"

namespace partix {

class ForwardEuler final : public Integrator {
 public:
  std::string_view name() const override { return "euler"; }
  std::string_view doc() const override { return "forward Euler: x += h v, v += h a(x, v); order 1, not symplectic"; }
  int order() const override { return 1; }
  StepResult step(PhaseSpace& s, bool a_valid, Derivatives& d, double t, double dt) override;

 private:
  Workspace ws_;
};

class Midpoint final : public Integrator {
 public:
  std::string_view name() const override { return "midpoint"; }
  std::string_view doc() const override { return "explicit midpoint (RK2): derivative at the half step; order 2"; }
  int order() const override { return 2; }
  StepResult step(PhaseSpace& s, bool a_valid, Derivatives& d, double t, double dt) override;

 private:
  Workspace ws_;
};

class Rk4 final : public Integrator {
 public:
  std::string_view name() const override { return "rk4"; }
  std::string_view doc() const override { return "classic fourth-order Runge-Kutta; 4 evaluations per step"; }
  int order() const override { return 4; }
  StepResult step(PhaseSpace& s, bool a_valid, Derivatives& d, double t, double dt) override;

 private:
  Workspace ws_;
};

}  // namespace partix
