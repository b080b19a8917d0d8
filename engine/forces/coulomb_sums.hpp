#pragma once
// The Coulomb field of a list of cells at one target, over a vector back
// end: the expansion about each cell's centre in moments of the offsets d
// of its charges, monopole Q, dipole p, traceless quadrupole
// Q2 = sum q (3 d d - d^2 I) and raw octupole O = sum q d d d (trace
// vector T_a = O_abb). With r = target - centre (r^2 + eps^2 in every
// inverse power, as in the point terms: the usual approximation for cells,
// exact for points), W_a = O_abc r_b r_c, O_rrr = W.r:
//   phi = Q/r + p.r/r^3 + r.Q2.r/(2 r^5) + (5/2) O_rrr/r^7 - (3/2) T.r/r^5,
//   E = -grad phi = Q r/r^3 + 3 (p.r) r/r^5 - p/r^3 - Q2 r/r^5 + (5/2) (r.Q2.r) r/r^7
//       + (35/2) O_rrr r/r^9 - (15/2) W/r^7 + (3/2) T/r^5 - (15/2) (T.r) r/r^7.
// The point charges use gravity's sum_points with the charges as masses
// (its a is -E).
#include <cstddef>

#include "../core/simd.hpp"
#include "gravity_sums.hpp"
#include "partix/core/parallel.hpp"
#include "partix/forces/force_kernel.hpp"

namespace partix::detail {

// The pair energy (1/2) sum_i q_i phi_i from each particle's potential per
// unit charge (its own term left out), as both solvers give it.
inline double charge_energy(const ForceState& s, const double* phi) {
  const double* q = s.store.scalar(Attr::Charge);
  return 0.5 * deterministic_sum(s.n(), [&](std::size_t i) { return q[i] * phi[i]; });
}

// Each charge's share of that energy, q_i phi_i / 2, added to e.
inline void add_charge_energies(const ForceState& s, const double* phi, double* e) {
  const double* q = s.store.scalar(Attr::Charge);
  for (std::size_t i = 0; i < s.n(); ++i) e[i] += 0.5 * q[i] * phi[i];
}

struct ChargeCells {
  const double *x, *y, *z, *q, *px, *py, *pz;
  const double* quad[6];  ///< xx, xy, xz, yy, yz, zz
  const double* oct[10];  ///< xxx, xxy, xxz, xyy, xyz, xzz, yyy, yyz, yzz, zzz
  std::size_t n;
};

template <class V>
GravitySum field_of_cells(const ChargeCells& c, double xi, double yi, double zi, double eps2) {
  const V vx = V::set1(xi), vy = V::set1(yi), vz = V::set1(zi), ve = V::set1(eps2);
  const V two = V::set1(2.0), three = V::set1(3.0), half = V::set1(0.5), p25 = V::set1(2.5), p15 = V::set1(1.5);
  const V p75 = V::set1(7.5), p175 = V::set1(17.5);
  LaneSums<V> s;
  simd::for_each_block<V>(c.n, [&](std::size_t j, auto k) {
    auto at = [&](const double* p) { return simd::load<V>(p + j, k); };
    const V rx = vx - at(c.x), ry = vy - at(c.y), rz = vz - at(c.z);
    const V r2 = simd::keep(k, fma(rx, rx, fma(ry, ry, fma(rz, rz, ve))));
    const V inv = rsqrt(r2), inv2 = inv * inv, inv3 = inv * inv2, inv5 = inv3 * inv2, inv7 = inv5 * inv2;
    const V Q = at(c.q), Px = at(c.px), Py = at(c.py), Pz = at(c.pz);
    const V Q0 = at(c.quad[0]), Q1 = at(c.quad[1]), Q2 = at(c.quad[2]), Q3 = at(c.quad[3]), Q4 = at(c.quad[4]),
            Q5 = at(c.quad[5]);
    const V qx = fma(Q0, rx, fma(Q1, ry, Q2 * rz));
    const V qy = fma(Q1, rx, fma(Q3, ry, Q4 * rz));
    const V qz = fma(Q2, rx, fma(Q4, ry, Q5 * rz));
    const V rqr = fma(rx, qx, fma(ry, qy, rz * qz));
    const V pr = fma(Px, rx, fma(Py, ry, Pz * rz));
    const V o0 = at(c.oct[0]), o1 = at(c.oct[1]), o2 = at(c.oct[2]), o3 = at(c.oct[3]), o4 = at(c.oct[4]);
    const V o5 = at(c.oct[5]), o6 = at(c.oct[6]), o7 = at(c.oct[7]), o8 = at(c.oct[8]), o9 = at(c.oct[9]);
    const V xx = rx * rx, yy = ry * ry, zz = rz * rz, xy2 = two * rx * ry, xz2 = two * rx * rz, yz2 = two * ry * rz;
    const V wx = fma(o0, xx, fma(o1, xy2, fma(o2, xz2, fma(o3, yy, fma(o4, yz2, o5 * zz)))));
    const V wy = fma(o1, xx, fma(o3, xy2, fma(o4, xz2, fma(o6, yy, fma(o7, yz2, o8 * zz)))));
    const V wz = fma(o2, xx, fma(o4, xy2, fma(o5, xz2, fma(o7, yy, fma(o8, yz2, o9 * zz)))));
    const V tx = o0 + o3 + o5, ty = o1 + o6 + o8, tz = o2 + o7 + o9;
    const V orrr = fma(wx, rx, fma(wy, ry, wz * rz));
    const V tr = fma(tx, rx, fma(ty, ry, tz * rz));
    // Radial coefficient: Q/r^3 + 3 (p.r)/r^5 + (5/2) rQr/r^7 + (35/2) O_rrr/r^9 - (15/2) T.r/r^7.
    const V radial = fma(
        Q, inv3,
        fma(three * pr, inv5, fma(p25 * rqr, inv7, fma(p175 * orrr, inv7 * inv2, fnma(p75 * tr, inv7, V::zero())))));
    // The rest: -p/r^3 - Q2 r/r^5 - (15/2) W/r^7 + (3/2) T/r^5.
    auto rest = [&](V p, V q, V w, V t) {
      return fma(p15 * t, inv5, fnma(p, inv3, fnma(q, inv5, fnma(p75 * w, inv7, V::zero()))));
    };
    s.ax = s.ax + fma(radial, rx, rest(Px, qx, wx, tx));
    s.ay = s.ay + fma(radial, ry, rest(Py, qy, wy, ty));
    s.az = s.az + fma(radial, rz, rest(Pz, qz, wz, tz));
    s.phi = s.phi +
            fma(Q, inv, fma(pr, inv3, fma(half * rqr, inv5, fma(p25 * orrr, inv7, fnma(p15 * tr, inv5, V::zero())))));
  });
  return s.total();
}

}  // namespace partix::detail
