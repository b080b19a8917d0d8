#pragma once
/// \file
/// What one code unit of length, mass and velocity is in CGS.

namespace partix {

/// The scene's units in CGS, written to snapshots as GADGET does
/// (UnitLength_in_cm, UnitMass_in_g, UnitVelocity_in_cm_per_s), so yt shows
/// physical quantities. The default 1, 1, 1 says "code units are CGS"; an
/// N-body scene sets what its units mean (a kpc, 1e10 solar masses, km/s).
struct Units {
  double length_in_cm = 1.0;
  double mass_in_g = 1.0;
  double velocity_in_cm_per_s = 1.0;
};

}  // namespace partix
