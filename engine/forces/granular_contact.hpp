#pragma once
// One granular contact, evaluated in its owner's orientation: a is the
// owner (the particle of lower id, or the particle at a wall), b the
// partner, n the unit normal from b to a. Both particles of a pair call
// this with the same arguments and take their own part of the result, so
// the two sides are exact negatives of each other.
#include <algorithm>
#include <cmath>

#include "partix/forces/granular.hpp"

namespace partix::detail {

struct ContactLaw {
  GranularModel model;
  double kn;  // Hooke k_n; Hertz K / sqrt(R*)
  double kt;  // Hooke k_t; Hertz: tangential factor of sqrt(R* delta)
  double c;   // dimensionless normal damping
  double ct;  // tangential dashpot / normal dashpot
  double mu, mu_roll;
  bool clamp;
};

struct ContactIn {
  double n[3];       // unit normal from b to a
  double delta;      // overlap, > 0
  double mstar;      // effective mass
  double rstar;      // effective radius
  double arm_a;      // centre of a to the contact point
  double arm_b;      // centre of b to the contact point (0 at a wall)
  double dv[3];      // v_a - v_b
  const double* wa;  // omega of a (3 values) or null
  const double* wb;  // omega of b or null (a wall)
  double slip[3];    // history at its last commit (zeros for a new contact)
  double roll[3];
  double tau;      // time since the history's commit
  double sqrt_mk;  // sqrt(m* k_n) when the caller knows it (uniform mass, Hooke), else 0
};

struct ContactOut {
  double f[3];         // force on a
  double torque_a[3];  // torque on a
  double torque_b[3];  // torque on b
  double slip[3];      // history as of this state
  double roll[3];
  double fn;       // normal force magnitude
  double energy;   // elastic energy stored in the contact
  double overlap;  // delta over the smaller radius (set by the caller)
};

[[gnu::always_inline]] inline double dot3(const double* a, const double* b) {
  return (a[0] * b[0] + a[1] * b[1]) + a[2] * b[2];
}
[[gnu::always_inline]] inline void cross3(const double* a, const double* b, double* o) {
  o[0] = a[1] * b[2] - a[2] * b[1];
  o[1] = a[2] * b[0] - a[0] * b[2];
  o[2] = a[0] * b[1] - a[1] * b[0];
}

// The old spring, turned into the present tangent plane with its length kept
// (the contact plane rotates as the pair rolls round each other).
[[gnu::always_inline]] inline void to_tangent_plane(double* s, const double* n) {
  const double len2 = dot3(s, s);
  if (len2 == 0.0) return;
  const double along = dot3(s, n);
  for (int c = 0; c < 3; ++c) s[c] -= along * n[c];
  const double now2 = dot3(s, s);
  if (now2 > 0.0) {
    const double scale = std::sqrt(len2 / now2);
    for (int c = 0; c < 3; ++c) s[c] *= scale;
  }
}

// Writes every field of o (in place: a returned ContactOut, 144 bytes, was
// copied out by memcpy, 9% of a dense packing's step).
[[gnu::always_inline]] inline void contact_into(const ContactLaw& law, const ContactIn& in, ContactOut& o) {
  o.overlap = 0.0;
  const double* n = in.n;
  const double d = in.delta;
  // Normal: spring and dashpot, never attractive when clamped.
  const double approach = -dot3(in.dv, n);  // d(delta)/dt
  double k_eff, fe, energy_n, tangential_k;
  if (law.model == GranularModel::Hooke) {
    k_eff = law.kn;
    fe = law.kn * d;
    energy_n = 0.5 * law.kn * d * d;
    tangential_k = law.kt;
  } else {
    const double sq = std::sqrt(in.rstar * d);
    k_eff = law.kn * std::sqrt(in.rstar);
    fe = k_eff * d * std::sqrt(d);
    energy_n = 0.4 * fe * d;
    tangential_k = law.kt * sq;
  }
  const double gamma_n = law.model == GranularModel::Hertz
                             ? law.c * std::sqrt(in.mstar * k_eff) * std::sqrt(std::sqrt(d))
                         : in.sqrt_mk > 0.0 ? law.c * in.sqrt_mk
                                            : law.c * std::sqrt(in.mstar * k_eff);
  double fn = fe + gamma_n * approach;
  if (law.clamp) fn = std::max(0.0, fn);
  o.fn = std::max(0.0, fn);
  // Velocity of a's surface relative to b's at the contact point.
  double vc[3] = {in.dv[0], in.dv[1], in.dv[2]};
  double spin[3] = {0.0, 0.0, 0.0};
  if (in.wa)
    for (int c = 0; c < 3; ++c) spin[c] += in.arm_a * in.wa[c];
  if (in.wb)
    for (int c = 0; c < 3; ++c) spin[c] += in.arm_b * in.wb[c];
  double sxn[3];
  cross3(spin, n, sxn);
  for (int c = 0; c < 3; ++c) vc[c] -= sxn[c];
  const double vn = dot3(vc, n);
  double vt[3];
  for (int c = 0; c < 3; ++c) vt[c] = vc[c] - vn * n[c];
  // Tangential spring on the accumulated displacement, capped by Coulomb.
  double s[3] = {in.slip[0], in.slip[1], in.slip[2]};
  to_tangent_plane(s, n);
  for (int c = 0; c < 3; ++c) s[c] += vt[c] * in.tau;
  const double gamma_t = law.ct * gamma_n;
  double ft[3];
  for (int c = 0; c < 3; ++c) ft[c] = -tangential_k * s[c] - gamma_t * vt[c];
  const double ft2 = dot3(ft, ft);
  const double cap = law.mu * o.fn;
  if (ft2 > cap * cap) {
    // Sliding: the force sits on the cone and the spring is what holds it.
    const double scale = cap / std::sqrt(ft2);
    for (int c = 0; c < 3; ++c) {
      ft[c] *= scale;
      s[c] = tangential_k > 0.0 ? -(ft[c] + gamma_t * vt[c]) / tangential_k : 0.0;
    }
  }
  for (int c = 0; c < 3; ++c) {
    o.f[c] = fn * n[c] + ft[c];
    o.slip[c] = s[c];
  }
  // Torques of the tangential force: arms -arm_a n and +arm_b n.
  double nxf[3];
  cross3(n, ft, nxf);
  for (int c = 0; c < 3; ++c) {
    o.torque_a[c] = -in.arm_a * nxf[c];
    o.torque_b[c] = -in.arm_b * nxf[c];
  }
  o.energy = energy_n + 0.5 * tangential_k * dot3(s, s);
  // Rolling resistance: a spring on the relative rolling angle (times R*),
  // capped at mu_r R* F_n, torque equal and opposite on the pair.
  if (law.mu_roll > 0.0) {
    double wr[3] = {0.0, 0.0, 0.0};
    if (in.wa)
      for (int c = 0; c < 3; ++c) wr[c] += in.wa[c];
    if (in.wb)
      for (int c = 0; c < 3; ++c) wr[c] -= in.wb[c];
    const double wn = dot3(wr, n);
    double r[3] = {in.roll[0], in.roll[1], in.roll[2]};
    to_tangent_plane(r, n);
    double vr[3];  // rolling velocity R* omega_t, and its dashpot as the tangential one
    for (int c = 0; c < 3; ++c) {
      vr[c] = in.rstar * (wr[c] - wn * n[c]);
      r[c] += vr[c] * in.tau;
    }
    double fr[3];
    for (int c = 0; c < 3; ++c) fr[c] = -tangential_k * r[c] - gamma_t * vr[c];
    const double fr_len = std::sqrt(dot3(fr, fr));
    const double rcap = law.mu_roll * o.fn;
    if (fr_len > rcap) {
      const double scale = fr_len > 0.0 ? rcap / fr_len : 0.0;
      for (int c = 0; c < 3; ++c) {
        fr[c] *= scale;
        r[c] = tangential_k > 0.0 ? -(fr[c] + gamma_t * vr[c]) / tangential_k : 0.0;
      }
    }
    for (int c = 0; c < 3; ++c) {
      o.torque_a[c] += in.rstar * fr[c];
      o.torque_b[c] -= in.rstar * fr[c];
      o.roll[c] = r[c];
    }
    o.energy += 0.5 * tangential_k * dot3(r, r);
  } else {
    for (double& r : o.roll) r = 0.0;
  }
}

inline ContactOut contact(const ContactLaw& law, const ContactIn& in) {
  ContactOut o;
  contact_into(law, in, o);
  return o;
}

}  // namespace partix::detail
