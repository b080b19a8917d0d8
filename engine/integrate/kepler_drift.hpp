#pragma once
// The Kepler drift: a body moved along its two-body orbit about a centre of
// G M = mu for a time dt, exactly up to rounding, in universal variables
// (Stumpff functions; Danby 1988, ch. 6.9), so one routine serves ellipses,
// parabolas and hyperbolas.
#include <array>

namespace partix::detail {

/// Advances the relative position r and velocity v by dt on the orbit of
/// gravitational parameter mu (mu <= 0: a straight line). Returns the
/// iterations the universal Kepler equation took.
int kepler_drift(double mu, double dt, std::array<double, 3>& r, std::array<double, 3>& v);

}  // namespace partix::detail
