#pragma once
// Symplectic family: semi-implicit Euler and leapfrog (velocity Verlet).
#include "partix/integrate/integrator.hpp"

namespace partix {

class SemiImplicitEuler final : public Integrator {
 public:
  std::string_view name() const override { return "semi-implicit-euler"; }
  std::string_view doc() const override { return "symplectic Euler: v += h a(x, v), then x += h v; order 1"; }
  int order() const override { return 1; }
  StepResult step(PhaseSpace& s, bool a_valid, Derivatives& d, double t, double dt) override;
};

class Leapfrog final : public Integrator {
 public:
  std::string_view name() const override { return "leapfrog"; }
  std::string_view doc() const override {
    return "leapfrog / velocity Verlet, kick-drift-kick; order 2, symplectic, one evaluation per step";
  }
  int order() const override { return 2; }
  StepResult step(PhaseSpace& s, bool a_valid, Derivatives& d, double t, double dt) override;
};

}  // namespace partix
