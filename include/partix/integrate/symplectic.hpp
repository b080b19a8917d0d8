#pragma once
/// \file
/// Symplectic family: semi-implicit Euler and leapfrog (velocity Verlet).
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

/// Fourth-order symplectic composition of three leapfrog steps of
/// w1 h, w0 h, w1 h with w1 = 1/(2 - 2^(1/3)), w0 = 1 - 2 w1 (Forest & Ruth
/// 1990, Yoshida 1990). The middle step runs backwards in time; the closing
/// kick of each substep is the next one's opening kick, so 3 evaluations.
class Yoshida4 final : public Integrator {
 public:
  std::string_view name() const override { return "yoshida4"; }
  std::string_view doc() const override {
    return "Yoshida / Forest-Ruth 4th-order symplectic composition of leapfrog; 3 evaluations per step";
  }
  int order() const override { return 4; }
  StepResult step(PhaseSpace& s, bool a_valid, Derivatives& d, double t, double dt) override;

 private:
  Leapfrog leapfrog_;
};

}  // namespace partix
