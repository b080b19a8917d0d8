#pragma once
/// \file
/// Settings of the adaptive and implicit methods, as a scene gives them
/// (`[simulation.adaptive]`, `[simulation.implicit]`). Plain data with the
/// defaults a C++ host gets by leaving fields alone; other methods ignore
/// them.
#include <optional>
#include <string>

namespace partix {

enum class StepController { PI, Integral };

struct AdaptiveDesc {
  double rtol = 1e-6;  ///< relative tolerance of the scaled error norm
  /// Absolute tolerance, in the state's units (length for positions,
  /// length/time for velocities). Unset: scaled with the scene at the first
  /// step, rtol * X for positions and rtol * V for velocities, X and V the
  /// largest |x| and |v| component of the state then (V = sqrt(X max|a|)
  /// for a scene at rest; see step_control.hpp), so a scene in AU and days
  /// gets the accuracy it gets in units of 1.
  std::optional<double> atol{};
  StepController controller = StepController::PI;
  double safety = 0.9;       ///< the new step aims at safety * the step that would just meet tolerance
  double factor_min = 0.2;   ///< the step shrinks by at most this factor at once
  double factor_max = 10.0;  ///< ... and grows by at most this one (never right after a rejection)
  double dt_max = 0.0;       ///< largest step, time; 0: no limit
  int max_rejections = 60;   ///< consecutive rejections before the run stops (step-size underflow)
  std::string base = "rk4";  ///< step doubling: the fixed-step method it doubles
  bool richardson = false;   ///< step doubling: keep the extrapolated (order p+1) solution
};

enum class NewtonMode { Linearised, Full };

struct ImplicitDesc {
  NewtonMode newton =
      NewtonMode::Linearised;      ///< one linearised solve per step (Baraff & Witkin), or Newton to tolerance
  double newton_tol = 1e-10;       ///< full Newton: stop when max |correction| <= tol * (max |v| + velocity scale)
  int newton_max_iterations = 20;  ///< full Newton: iterations before the run stops with an error
  double cg_tol = 1e-12;           ///< conjugate gradient: relative residual (in the preconditioned norm)
  int cg_max_iterations = 0;       ///< 0: the number of unknowns (CG's exact-arithmetic bound) plus 100
};

/// `ias15`'s own accuracy parameter ([simulation.ias15]); it takes dt_max
/// and max_rejections from AdaptiveDesc.
struct Ias15Desc {
  /// Bound on the last term of the step's acceleration series relative to
  /// the acceleration, max|b6| / max|a| (Rein & Spiegel 2015): the step
  /// chosen is dt (epsilon / that)^(1/7). REBOUND's default. At least
  /// kMinEpsilon: below it b6 is rounding noise (a seventh divided
  /// difference of the accelerations amplifies their rounding), the ratio
  /// never falls under epsilon and the step shrinks without bound (at
  /// 1e-13 Kepler e = 0.9 crawls at dt ~ 1e-9).
  double epsilon = 1e-9;
  static constexpr double kMinEpsilon = 1e-12;
};

/// The Wisdom-Holman map's settings ([simulation.wh]).
struct WhDesc {
  /// Order of the symplectic corrector (Wisdom, Holman & Touma 1996): 0
  /// (none), 3, 5, 7, 11 or 17. A corrector of order k makes the error of
  /// a nearly Keplerian system O(eps dt^k + eps^2 dt^2), eps the ratio of
  /// the interaction to the Kepler forces; it costs 2 (k - 1) more evaluations
  /// per step, as every step's state is an output here.
  int corrector = 0;
  static bool valid_corrector(int k) { return k == 0 || k == 3 || k == 5 || k == 7 || k == 11 || k == 17; }
};

/// Block individual time steps ([simulation.block], `block-leapfrog`).
struct BlockDesc {
  /// Accuracy parameter of dt_i = sqrt(2 eta length / |a_i|); GADGET's
  /// ErrTolIntAccuracy, whose usual value this is.
  double eta = 0.025;
  /// The length of the criterion; 0: the gravity kernel's softening, set
  /// by build_system (a scene file with neither is refused). Left at 0 in
  /// a hand-made integrator, there is no criterion: every particle takes dt.
  double length = 0.0;
  /// Deepest bin: steps down to dt / 2^max_level, in 1..30; a particle
  /// that wants less is held there (and counted in the diagnostics).
  int max_level = 16;
};

struct IntegratorOptions {
  AdaptiveDesc adaptive{};
  ImplicitDesc implicit{};
  Ias15Desc ias15{};
  WhDesc wh{};
  BlockDesc block{};
};

}  // namespace partix
