#pragma once
/// \file
/// Symmetric splitting methods with optimised coefficients: a palindromic
/// sequence of drifts x += a_k h v and kicks v += b_k h a(x), the
/// Runge-Kutta-Nystrom methods of McLachlan (1995) and Blanes & Moan (2002).
/// Symplectic and time-symmetric for forces of position alone, like
/// leapfrog and yoshida4, with much smaller error constants than the
/// Yoshida composition of the same order.
#include <string>
#include <vector>

#include "partix/integrate/integrator.hpp"

namespace partix {

struct SplittingScheme {
  std::string name, doc;
  int order = 2;
  /// True: kick, drift, kick, ..., kick (the last kick's accelerations are
  /// the next step's first: one evaluation fewer). False: drift first and
  /// last.
  bool kick_first = true;
  std::vector<double> drifts{}, kicks{};  ///< in the order applied; each sums to 1
};

/// McLachlan's SB3A (1995; odeint's symplectic_rkn_sb3a_mclachlan): order
/// 4, drift-first, 6 drifts and 5 kicks, so 5 evaluations per step.
SplittingScheme mclachlan_sb3a();
/// Blanes & Moan's SRKN_11^b (2002, Table 3): order 6, kick-first, 11
/// drifts and 12 kicks, 11 evaluations per step.
SplittingScheme blanes_moan6();

class SplittingMethod final : public Integrator {
 public:
  explicit SplittingMethod(SplittingScheme s);
  std::string_view name() const override { return s_.name; }
  std::string_view doc() const override { return s_.doc; }
  int order() const override { return s_.order; }
  StepResult step(PhaseSpace& s, bool a_valid, Derivatives& d, double t, double dt) override;

 private:
  SplittingScheme s_;
};

}  // namespace partix
