#pragma once
/// \file
/// The Boris pusher for charged particles in magnetic fields, drift-kick-
/// drift: x_h = x + (h/2) v; at (x_h, t + h/2) every force but the magnetic
/// one gives a, the magnetic kernels give Omega = q B / m; then
/// v- = v + (h/2) a, v+ = v- rotated about Omega by 2 arctan(|Omega| h / 2)
/// (t = Omega h/2, s = 2 t/(1 + t^2), v' = v- + v- x t, v+ = v- + v' x s),
/// v_new = v+ + (h/2) a, x_new = x_h + (h/2) v_new.
///
/// The rotation preserves |v| exactly, so in a pure magnetic field the
/// kinetic energy is conserved to round-off for any step; the numerical
/// gyro-radius is exactly v_perp / |Omega| and the E x B drift exact in
/// uniform fields. Second order, time-symmetric, one evaluation per step.
/// Without a magnetic kernel it is the position-Verlet leapfrog. Forces that
/// depend on velocity other than through v x B (drag, damping) are evaluated
/// at the step's start velocity: the method is first order in those forces
/// (still second order in the position-dependent and magnetic ones).
#include <vector>

#include "partix/integrate/integrator.hpp"

namespace partix {

class Boris final : public Integrator {
 public:
  std::string_view name() const override { return "boris"; }
  std::string_view doc() const override {
    return "Boris pusher: drift, half kick, exact-energy magnetic rotation, half kick, drift; order 2, one "
           "evaluation per step";
  }
  int order() const override { return 2; }
  StepResult step(PhaseSpace& s, bool a_valid, Derivatives& d, double t, double dt) override;

 private:
  std::vector<double> omega_;
};

}  // namespace partix
