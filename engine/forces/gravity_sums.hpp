#pragma once
// The inner sums of gravity: one target against a list of point masses
// (particle-particle) or of cells with quadrupoles (particle-cell), G = 1.
// Written once over a vector back end V (core/simd.hpp); the untemplated
// overloads take the native one.
//
// 1/sqrt(r^2) is the back end's refined rsqrt (~1e-16 relative in double,
// the accuracy of sqrt and a division, at a fraction of their cost). Lanes
// are summed in a fixed order, so results do not depend on the thread
// count. Pairs at r^2 == 0 (a target with itself, or coincident particles
// without softening) contribute nothing.
//
// Single precision (the mixed mode) runs the same code on floats:
// coordinates relative to the group's centre, so floats keep the precision
// the offsets need; lane sums in double.
#include <cstddef>

#include "../core/simd.hpp"

namespace partix::detail {

struct GravitySum {
  double a[3] = {0.0, 0.0, 0.0};
  double phi = 0.0;  // sum of m / r (positive)
};

template <class T>
struct CellList {
  const T *x, *y, *z, *m, *q0, *q1, *q2, *q3, *q4, *q5;
  std::size_t n;
};

template <class V>
struct LaneSums {
  V ax = V::zero(), ay = ax, az = ax, phi = ax;
  GravitySum total() const { return {{hsum(ax), hsum(ay), hsum(az)}, hsum(phi)}; }
};

// m == nullptr: every source has mass 1 (the caller scales). T is the
// element type, not deduced, so that arguments convert as they would to a
// plain function.
// Past the end of the list r^2 is set to 0, which zeroes every term there.
template <class V, class T = simd::Elem<V>>
GravitySum sum_points(const simd::Elem<V>* X, const simd::Elem<V>* Y, const simd::Elem<V>* Z, const simd::Elem<V>* M,
                      std::size_t n, simd::Elem<V> xi, simd::Elem<V> yi, simd::Elem<V> zi, simd::Elem<V> eps2) {
  const V vx = V::set1(xi), vy = V::set1(yi), vz = V::set1(zi), ve = V::set1(eps2);
  LaneSums<V> s;
  simd::for_each_block<V>(n, [&](std::size_t j, auto k) {
    const V dx = simd::load<V>(X + j, k) - vx, dy = simd::load<V>(Y + j, k) - vy, dz = simd::load<V>(Z + j, k) - vz;
    const V r2 = simd::keep(k, fma(dx, dx, fma(dy, dy, fma(dz, dz, ve))));
    const V inv = rsqrt(r2);
    const V w = M ? simd::load<V>(M + j, k) * inv : inv;
    const V w3 = w * (inv * inv);
    s.ax = fma(w3, dx, s.ax), s.ay = fma(w3, dy, s.ay), s.az = fma(w3, dz, s.az);
    s.phi = s.phi + w;
  });
  return s.total();
}

// With r = target - com:  phi = M/r + r.Q.r / (2 r^5)  (sign: positive sum),
//   a = -M r/r^3 + Q r/r^5 - (5/2) (r.Q.r) r / r^7.
// Softening enters as r^2 + eps^2, as in the particle terms.
template <class V, class T = simd::Elem<V>>
GravitySum sum_cells(const CellList<simd::Elem<V>>& c, simd::Elem<V> xi, simd::Elem<V> yi, simd::Elem<V> zi,
                     simd::Elem<V> eps2) {
  const V vx = V::set1(xi), vy = V::set1(yi), vz = V::set1(zi), ve = V::set1(eps2);
  const V m25 = V::set1(T(-2.5)), half = V::set1(T(0.5));
  LaneSums<V> s;
  simd::for_each_block<V>(c.n, [&](std::size_t j, auto k) {
    auto at = [&](const T* p) { return simd::load<V>(p + j, k); };
    const V rx = vx - at(c.x), ry = vy - at(c.y), rz = vz - at(c.z);
    const V r2 = simd::keep(k, fma(rx, rx, fma(ry, ry, fma(rz, rz, ve))));
    const V inv = rsqrt(r2), inv2 = inv * inv, inv3 = inv * inv2, inv5 = inv3 * inv2;
    const V m = at(c.m), Q0 = at(c.q0), Q1 = at(c.q1), Q2 = at(c.q2), Q3 = at(c.q3), Q4 = at(c.q4), Q5 = at(c.q5);
    const V qx = fma(Q0, rx, fma(Q1, ry, Q2 * rz));
    const V qy = fma(Q1, rx, fma(Q3, ry, Q4 * rz));
    const V qz = fma(Q2, rx, fma(Q4, ry, Q5 * rz));
    const V rqr = fma(rx, qx, fma(ry, qy, rz * qz));
    // radial = -M inv^3 - 2.5 rqr inv^7
    const V radial = fms(m25 * rqr, inv5 * inv2, m * inv3);
    s.ax = fma(radial, rx, fma(qx, inv5, s.ax));
    s.ay = fma(radial, ry, fma(qy, inv5, s.ay));
    s.az = fma(radial, rz, fma(qz, inv5, s.az));
    s.phi = s.phi + fma(m, inv, half * (rqr * inv5));
  });
  return s.total();
}

template <class T>
GravitySum sum_points(const T* X, const T* Y, const T* Z, const T* M, std::size_t n, T xi, T yi, T zi, T eps2) {
  return sum_points<simd::Native<T>>(X, Y, Z, M, n, xi, yi, zi, eps2);
}

template <class T>
GravitySum sum_cells(const CellList<T>& c, T xi, T yi, T zi, T eps2) {
  return sum_cells<simd::Native<T>>(c, xi, yi, zi, eps2);
}

}  // namespace partix::detail
