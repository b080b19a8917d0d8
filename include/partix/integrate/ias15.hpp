#pragma once
/// \file
/// A 15th-order Gauss-Radau integrator with adaptive steps in the manner of
/// IAS15 (Rein & Spiegel 2015; Everhart 1985): the acceleration over a step
/// is a degree-7 polynomial fitted at the Gauss-Radau nodes by a
/// predictor-corrector iteration; the step follows from its last
/// coefficient; positions and velocities are kept with compensated sums,
/// so the energy error of a long run grows as rounding does (Brouwer's
/// law).
#include <array>
#include <vector>

#include "partix/integrate/integrator.hpp"
#include "partix/integrate/options.hpp"

namespace partix {

class Ias15 final : public Integrator {
 public:
  explicit Ias15(const IntegratorOptions& o);
  std::string_view name() const override { return "ias15"; }
  std::string_view doc() const override {
    return "Gauss-Radau 15th-order predictor-corrector with adaptive steps (IAS15-style), compensated sums";
  }
  int order() const override { return 15; }
  StepResult step(PhaseSpace& s, bool a_valid, Derivatives& d, double t, double dt) override;
  StepCounters counters() const override { return counters_; }
  /// The predicted series, the last accepted one and the compensation
  /// terms: a resumed run continues with the same bits.
  std::vector<double> state() const override;
  void state_into(std::vector<double>& out) const override;
  void set_state(std::span<const double> s) override;

 private:
  static constexpr int kNodes = 7;  // Gauss-Radau nodes after t = 0
  using Series = std::array<std::vector<double>, kNodes>;
  void resize(std::size_t len);
  // b and e for the next step from the accepted br, er, for a step q times
  // the last one.
  void predict(double q);
  Ias15Desc desc_;
  AdaptiveDesc adaptive_;
  std::size_t len_ = 0;
  double dt_last_done_ = 0.0;
  Series b_{}, e_{}, br_{}, er_{}, g_{};
  std::vector<double> csx_{}, csv_{}, a0_{}, at_{}, xs_{}, vs_{};
  StepCounters counters_{};
};

}  // namespace partix
