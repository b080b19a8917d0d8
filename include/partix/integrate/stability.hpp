#pragma once
/// \file
/// Where an integrator stops being stable: measured on the method itself,
/// not taken from a table, so a host's registered method gets it too.
#include <string_view>

#include "partix/integrate/options.hpp"

namespace partix {

/// The stability limit of a method on the undamped oscillator
/// x'' = -w^2 x: the largest h w for which no step amplifies the state
/// (the method's interval on the imaginary axis). Measured by stepping the
/// unit oscillator with the registered method and taking the spectral
/// radius of its one-step map: 2 for leapfrog, 2 sqrt(2) for rk4, about
/// 1.57 for yoshida4. 0 when no step is stable (forward Euler and the
/// midpoint method gain energy at any step), infinity when every step is
/// (backward Euler). Adaptive methods are probed with their step pinned:
/// the limit their controller runs into on a stiff mode.
/// Throws std::invalid_argument for an unknown name.
double oscillator_stability_limit(std::string_view integrator, const IntegratorOptions& options = {});

}  // namespace partix
