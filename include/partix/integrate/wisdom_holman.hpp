#pragma once
/// \file
/// The Wisdom-Holman map (Wisdom & Holman 1991) in Jacobi coordinates, as
/// REBOUND's WHFast uses it (Rein & Tamayo 2015): the Hamiltonian split
/// into Kepler motions about the interior masses, drifted exactly, and the
/// small rest (the planets' pull on one another), kicked; symplectic
/// correctors of order 3 to 17 (Wisdom, Holman & Touma 1996). For a
/// dominant central mass the error is eps times leapfrog's, eps the ratio
/// of the planets' forces to the central one.
///
/// The Kepler part comes from the system (Derivatives::kepler_part): pair
/// gravity, whose most massive particle becomes the central body, or a
/// fixed point mass, about which every particle's orbit is drifted. With
/// neither, the drift is a straight line and the map is leapfrog.
#include <cstddef>
#include <vector>

#include "partix/integrate/integrator.hpp"
#include "partix/integrate/options.hpp"

namespace partix {

class WisdomHolman final : public Integrator {
 public:
  explicit WisdomHolman(const IntegratorOptions& o);
  std::string_view name() const override { return "wh"; }
  std::string_view doc() const override {
    return "Wisdom-Holman map in Jacobi coordinates with symplectic correctors (WHFast-style), for a dominant "
           "central mass";
  }
  int order() const override { return 2; }
  StepResult step(PhaseSpace& s, bool a_valid, Derivatives& d, double t, double dt) override;
  /// The frame (body order), the corrected Jacobi state and the last output,
  /// so that a resumed run continues the same map with the same bits.
  std::vector<double> state() const override;
  void state_into(std::vector<double>& out) const override;
  void set_state(std::span<const double> s) override;

 private:
  // Jacobi (or, about a fixed mass, heliocentric) state of body j: x at
  // 6 j, v at 6 j + 3.
  using Coords = std::vector<double>;
  // Jacobi coordinates under pair gravity; otherwise the particles' own,
  // relative to the fixed mass (if any), where each drifts on its own.
  bool jacobi() const { return kepler_.fixed_gm <= 0.0 && kepler_.G > 0.0; }
  void set_frame(Derivatives& d, const double* x, std::size_t n, std::size_t stride);
  bool continues(const PhaseSpace& s, double dt) const;
  void to_jacobi(const double* x, const double* v, Coords& w) const;
  void from_jacobi(const Coords& w, double* x, double* v) const;
  void drift(Coords& w, double h) const;
  void kick(Coords& w, double h, double t, Derivatives& d, double* a);
  void corrector(Coords& w, double dt, double inverse, double t, Derivatives& d, double* a);
  void corrector_z(Coords& w, double a, double b, double t, Derivatives& d, double* a_buf);

  WhDesc desc_;
  KeplerPart kepler_{};
  std::size_t n_ = 0, stride_ = 0;
  std::vector<std::size_t> slot_;     // slot of body j (the central body first)
  std::vector<double> m_, interior_;  // mass of body j, and of bodies 0..j
  Coords w_{};                        // the map's own (corrected) state after the last step
  Coords out_{};                      // the inertial state that step returned, body by body
  Coords sync_{};                     // scratch: w_ with the inverse corrector applied
  double dt_ = 0.0;                   // the step w_ was corrected for
  std::vector<double> xs_{}, vs_{};   // inertial scratch blocks for kicks
};

}  // namespace partix
