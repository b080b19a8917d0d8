#pragma once
/// \file
/// The stability advisor: the largest stable step of a scene for its
/// method, from what the kernels know, compared with the scene's dt
/// (`partix info`, and the message of a run that blew up).
#include <limits>
#include <string>
#include <vector>

#include "partix/forces/force_kernel.hpp"

namespace partix {

class System;

struct StabilityAdvice {
  std::string integrator;
  /// The fastest mode that bounds stability, rad/time (0: none known):
  /// the largest |eigenvalue|^(1/2) of da/dx over the kernels with a
  /// Jacobian (power iteration at the current state), or a kernel's hint
  /// (a granular contact).
  double omega = 0.0;
  std::string source;
  /// The method's limit of h w on the undamped oscillator (0: no step is
  /// stable; infinity: every step is); see oscillator_stability_limit().
  double method_limit = 0.0;
  /// method_limit / omega: the largest stable step (infinity: no bound).
  double dt_limit = std::numeric_limits<double>::infinity();
  bool adaptive = false;  ///< the method chooses its step: dt_limit caps it
  /// Faster motions that do not make a run unstable, only unresolved
  /// (pairs inside gravity's softening length).
  std::vector<FrequencyHint> unresolved{};
  /// Lines for a person: the mode, the limit and how dt compares.
  std::vector<std::string> describe(double dt) const;
  /// True when dt exceeds the limit of a fixed-step method.
  bool exceeded(double dt) const { return !adaptive && dt > dt_limit; }
};

/// Estimates the advice at the system's current state. The power
/// iteration costs up to 200 Jacobian products (counted in the system's
/// counters).
StabilityAdvice advise_stability(System& sys);

}  // namespace partix
