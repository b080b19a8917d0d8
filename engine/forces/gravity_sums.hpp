#pragma once
// The inner sums of gravity: one target against a list of point masses
// (particle-particle) or of cells with quadrupoles (particle-cell), G = 1.
//
// With AVX-512, 1/sqrt(r^2) is rsqrt14 refined by two Newton steps
// (relative error ~1e-16, the same as sqrt + div) at a fraction of the
// cost of the double-precision square root and division. Lanes are summed
// in a fixed order, so results do not depend on the thread count.
// Pairs at r^2 == 0 (a target with itself, or coincident particles without
// softening) contribute nothing.
#include <cmath>
#include <cstddef>

#if defined(__AVX512F__)
#include <immintrin.h>
#endif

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

#if defined(__AVX512F__)
inline __m512d rsqrt_refined(__m512d r2) {
  const __m512d three_half = _mm512_set1_pd(1.5);
  const __m512d h = _mm512_mul_pd(_mm512_set1_pd(0.5), r2);
  __m512d y = _mm512_maskz_rsqrt14_pd(0xFF, r2);
  y = _mm512_mul_pd(y, _mm512_fnmadd_pd(_mm512_mul_pd(h, y), y, three_half));
  y = _mm512_mul_pd(y, _mm512_fnmadd_pd(_mm512_mul_pd(h, y), y, three_half));
  return _mm512_maskz_mov_pd(_mm512_cmp_pd_mask(r2, _mm512_setzero_pd(), _CMP_GT_OQ), y);
}

// Fixed-order horizontal sum (the intrinsic reduce trips GCC 12's
// maybe-uninitialized warning).
inline double hsum(__m512d v) {
  alignas(64) double l[8];
  _mm512_store_pd(l, v);
  return ((l[0] + l[1]) + (l[2] + l[3])) + ((l[4] + l[5]) + (l[6] + l[7]));
}

inline __mmask8 tail_mask(std::size_t left) { return left >= 8 ? 0xFF : static_cast<__mmask8>((1u << left) - 1); }
#endif

// m == nullptr: every source has mass 1 (the caller scales).
inline GravitySum sum_points(const double* X, const double* Y, const double* Z, const double* M, std::size_t n,
                             double xi, double yi, double zi, double eps2) {
  GravitySum out;
#if defined(__AVX512F__)
  const __m512d vx = _mm512_set1_pd(xi), vy = _mm512_set1_pd(yi), vz = _mm512_set1_pd(zi), ve = _mm512_set1_pd(eps2);
  __m512d ax = _mm512_setzero_pd(), ay = ax, az = ax, ap = ax;
  for (std::size_t j = 0; j < n; j += 8) {
    const __mmask8 k = tail_mask(n - j);
    const __m512d dx = _mm512_maskz_sub_pd(k, _mm512_maskz_loadu_pd(k, X + j), vx);
    const __m512d dy = _mm512_maskz_sub_pd(k, _mm512_maskz_loadu_pd(k, Y + j), vy);
    const __m512d dz = _mm512_maskz_sub_pd(k, _mm512_maskz_loadu_pd(k, Z + j), vz);
    const __m512d r2 =
        _mm512_maskz_mov_pd(k, _mm512_fmadd_pd(dx, dx, _mm512_fmadd_pd(dy, dy, _mm512_fmadd_pd(dz, dz, ve))));
    const __m512d inv = rsqrt_refined(r2);
    const __m512d w = M ? _mm512_mul_pd(_mm512_maskz_loadu_pd(k, M + j), inv) : inv;
    const __m512d w3 = _mm512_mul_pd(w, _mm512_mul_pd(inv, inv));
    ax = _mm512_fmadd_pd(w3, dx, ax);
    ay = _mm512_fmadd_pd(w3, dy, ay);
    az = _mm512_fmadd_pd(w3, dz, az);
    ap = _mm512_add_pd(ap, w);
  }
  out.a[0] = hsum(ax), out.a[1] = hsum(ay), out.a[2] = hsum(az);
  out.phi = hsum(ap);
#else
  for (std::size_t j = 0; j < n; ++j) {
    const double dx = X[j] - xi, dy = Y[j] - yi, dz = Z[j] - zi;
    const double r2 = dx * dx + dy * dy + dz * dz + eps2;
    const double inv = r2 > 0.0 ? 1.0 / std::sqrt(r2) : 0.0;
    const double w = (M ? M[j] : 1.0) * inv, w3 = w * inv * inv;
    out.a[0] += w3 * dx, out.a[1] += w3 * dy, out.a[2] += w3 * dz, out.phi += w;
  }
#endif
  return out;
}

// With r = target - com:  phi = M/r + r.Q.r / (2 r^5)  (sign: positive sum),
//   a = -M r/r^3 + Q r/r^5 - (5/2) (r.Q.r) r / r^7.
// Softening enters as r^2 + eps^2, as in the particle terms.
inline GravitySum sum_cells(const CellList<double>& c, double xi, double yi, double zi, double eps2) {
  GravitySum out;
#if defined(__AVX512F__)
  const __m512d vx = _mm512_set1_pd(xi), vy = _mm512_set1_pd(yi), vz = _mm512_set1_pd(zi), ve = _mm512_set1_pd(eps2);
  const __m512d m25 = _mm512_set1_pd(-2.5), half = _mm512_set1_pd(0.5);
  __m512d ax = _mm512_setzero_pd(), ay = ax, az = ax, ap = ax;
  for (std::size_t j = 0; j < c.n; j += 8) {
    const __mmask8 k = tail_mask(c.n - j);
    const __m512d rx = _mm512_maskz_sub_pd(k, vx, _mm512_maskz_loadu_pd(k, c.x + j));
    const __m512d ry = _mm512_maskz_sub_pd(k, vy, _mm512_maskz_loadu_pd(k, c.y + j));
    const __m512d rz = _mm512_maskz_sub_pd(k, vz, _mm512_maskz_loadu_pd(k, c.z + j));
    const __m512d r2 =
        _mm512_maskz_mov_pd(k, _mm512_fmadd_pd(rx, rx, _mm512_fmadd_pd(ry, ry, _mm512_fmadd_pd(rz, rz, ve))));
    const __m512d inv = rsqrt_refined(r2), inv2 = _mm512_mul_pd(inv, inv);
    const __m512d inv3 = _mm512_mul_pd(inv, inv2), inv5 = _mm512_mul_pd(inv3, inv2);
    const __m512d m = _mm512_maskz_loadu_pd(k, c.m + j);
    const __m512d Q0 = _mm512_maskz_loadu_pd(k, c.q0 + j), Q1 = _mm512_maskz_loadu_pd(k, c.q1 + j),
                  Q2 = _mm512_maskz_loadu_pd(k, c.q2 + j), Q3 = _mm512_maskz_loadu_pd(k, c.q3 + j),
                  Q4 = _mm512_maskz_loadu_pd(k, c.q4 + j), Q5 = _mm512_maskz_loadu_pd(k, c.q5 + j);
    const __m512d qx = _mm512_fmadd_pd(Q0, rx, _mm512_fmadd_pd(Q1, ry, _mm512_mul_pd(Q2, rz)));
    const __m512d qy = _mm512_fmadd_pd(Q1, rx, _mm512_fmadd_pd(Q3, ry, _mm512_mul_pd(Q4, rz)));
    const __m512d qz = _mm512_fmadd_pd(Q2, rx, _mm512_fmadd_pd(Q4, ry, _mm512_mul_pd(Q5, rz)));
    const __m512d rqr = _mm512_fmadd_pd(rx, qx, _mm512_fmadd_pd(ry, qy, _mm512_mul_pd(rz, qz)));
    // radial = -M inv^3 - 2.5 rqr inv^7
    const __m512d radial = _mm512_fmsub_pd(_mm512_mul_pd(m25, rqr), _mm512_mul_pd(inv5, inv2), _mm512_mul_pd(m, inv3));
    ax = _mm512_fmadd_pd(radial, rx, _mm512_fmadd_pd(qx, inv5, ax));
    ay = _mm512_fmadd_pd(radial, ry, _mm512_fmadd_pd(qy, inv5, ay));
    az = _mm512_fmadd_pd(radial, rz, _mm512_fmadd_pd(qz, inv5, az));
    ap = _mm512_add_pd(ap, _mm512_fmadd_pd(m, inv, _mm512_mul_pd(half, _mm512_mul_pd(rqr, inv5))));
  }
  out.a[0] = hsum(ax), out.a[1] = hsum(ay), out.a[2] = hsum(az);
  out.phi = hsum(ap);
#else
  for (std::size_t j = 0; j < c.n; ++j) {
    const double rx = xi - c.x[j], ry = yi - c.y[j], rz = zi - c.z[j];
    const double r2 = rx * rx + ry * ry + rz * rz + eps2;
    const double inv = 1.0 / std::sqrt(r2), inv2 = inv * inv, inv3 = inv * inv2, inv5 = inv3 * inv2;
    const double qx = c.q0[j] * rx + c.q1[j] * ry + c.q2[j] * rz;
    const double qy = c.q1[j] * rx + c.q3[j] * ry + c.q4[j] * rz;
    const double qz = c.q2[j] * rx + c.q4[j] * ry + c.q5[j] * rz;
    const double rqr = rx * qx + ry * qy + rz * qz;
    const double radial = -c.m[j] * inv3 - 2.5 * rqr * inv5 * inv2;
    out.a[0] += radial * rx + qx * inv5, out.a[1] += radial * ry + qy * inv5, out.a[2] += radial * rz + qz * inv5;
    out.phi += c.m[j] * inv + 0.5 * rqr * inv5;
  }
#endif
  return out;
}

// Single-precision versions for mixed precision: coordinates relative to
// the group's centre (so floats keep the precision the offsets need),
// rsqrt14 plus one Newton step (~1e-7), 16 lanes, lane sums in double.
#if defined(__AVX512F__)
inline __m512 rsqrt_refined(__m512 r2) {
  const __m512 h = _mm512_mul_ps(_mm512_set1_ps(0.5f), r2);
  __m512 y = _mm512_maskz_rsqrt14_ps(0xFFFF, r2);
  y = _mm512_mul_ps(y, _mm512_fnmadd_ps(_mm512_mul_ps(h, y), y, _mm512_set1_ps(1.5f)));
  return _mm512_maskz_mov_ps(_mm512_cmp_ps_mask(r2, _mm512_setzero_ps(), _CMP_GT_OQ), y);
}
inline double hsum(__m512 v) {
  alignas(64) float l[16];
  _mm512_store_ps(l, v);
  double s[4] = {0, 0, 0, 0};
  for (int k = 0; k < 16; ++k) s[k & 3] += l[k];
  return (s[0] + s[1]) + (s[2] + s[3]);
}
inline __mmask16 tail_mask16(std::size_t left) {
  return left >= 16 ? 0xFFFF : static_cast<__mmask16>((1u << left) - 1);
}
#endif

inline GravitySum sum_points(const float* X, const float* Y, const float* Z, const float* M, std::size_t n, float xi,
                             float yi, float zi, float eps2) {
  GravitySum out;
#if defined(__AVX512F__)
  const __m512 vx = _mm512_set1_ps(xi), vy = _mm512_set1_ps(yi), vz = _mm512_set1_ps(zi), ve = _mm512_set1_ps(eps2);
  __m512 ax = _mm512_setzero_ps(), ay = ax, az = ax, ap = ax;
  for (std::size_t j = 0; j < n; j += 16) {
    const __mmask16 k = tail_mask16(n - j);
    const __m512 dx = _mm512_maskz_sub_ps(k, _mm512_maskz_loadu_ps(k, X + j), vx);
    const __m512 dy = _mm512_maskz_sub_ps(k, _mm512_maskz_loadu_ps(k, Y + j), vy);
    const __m512 dz = _mm512_maskz_sub_ps(k, _mm512_maskz_loadu_ps(k, Z + j), vz);
    const __m512 r2 =
        _mm512_maskz_mov_ps(k, _mm512_fmadd_ps(dx, dx, _mm512_fmadd_ps(dy, dy, _mm512_fmadd_ps(dz, dz, ve))));
    const __m512 inv = rsqrt_refined(r2);
    const __m512 w = _mm512_mul_ps(_mm512_maskz_loadu_ps(k, M + j), inv);
    const __m512 w3 = _mm512_mul_ps(w, _mm512_mul_ps(inv, inv));
    ax = _mm512_fmadd_ps(w3, dx, ax);
    ay = _mm512_fmadd_ps(w3, dy, ay);
    az = _mm512_fmadd_ps(w3, dz, az);
    ap = _mm512_add_ps(ap, w);
  }
  out.a[0] = hsum(ax), out.a[1] = hsum(ay), out.a[2] = hsum(az), out.phi = hsum(ap);
#else
  for (std::size_t j = 0; j < n; ++j) {
    const float dx = X[j] - xi, dy = Y[j] - yi, dz = Z[j] - zi;
    const float r2 = dx * dx + dy * dy + dz * dz + eps2;
    const float inv = r2 > 0.0f ? 1.0f / std::sqrt(r2) : 0.0f;
    const float w = M[j] * inv, w3 = w * inv * inv;
    out.a[0] += w3 * dx, out.a[1] += w3 * dy, out.a[2] += w3 * dz, out.phi += w;
  }
#endif
  return out;
}

inline GravitySum sum_cells(const CellList<float>& c, float xi, float yi, float zi, float eps2) {
  GravitySum out;
#if defined(__AVX512F__)
  const __m512 vx = _mm512_set1_ps(xi), vy = _mm512_set1_ps(yi), vz = _mm512_set1_ps(zi), ve = _mm512_set1_ps(eps2);
  const __m512 m25 = _mm512_set1_ps(-2.5f), half = _mm512_set1_ps(0.5f);
  __m512 ax = _mm512_setzero_ps(), ay = ax, az = ax, ap = ax;
  for (std::size_t j = 0; j < c.n; j += 16) {
    const __mmask16 k = tail_mask16(c.n - j);
    const __m512 rx = _mm512_maskz_sub_ps(k, vx, _mm512_maskz_loadu_ps(k, c.x + j));
    const __m512 ry = _mm512_maskz_sub_ps(k, vy, _mm512_maskz_loadu_ps(k, c.y + j));
    const __m512 rz = _mm512_maskz_sub_ps(k, vz, _mm512_maskz_loadu_ps(k, c.z + j));
    const __m512 r2 =
        _mm512_maskz_mov_ps(k, _mm512_fmadd_ps(rx, rx, _mm512_fmadd_ps(ry, ry, _mm512_fmadd_ps(rz, rz, ve))));
    const __m512 inv = rsqrt_refined(r2), inv2 = _mm512_mul_ps(inv, inv);
    const __m512 inv3 = _mm512_mul_ps(inv, inv2), inv5 = _mm512_mul_ps(inv3, inv2);
    const __m512 m = _mm512_maskz_loadu_ps(k, c.m + j);
    const __m512 Q0 = _mm512_maskz_loadu_ps(k, c.q0 + j), Q1 = _mm512_maskz_loadu_ps(k, c.q1 + j),
                 Q2 = _mm512_maskz_loadu_ps(k, c.q2 + j), Q3 = _mm512_maskz_loadu_ps(k, c.q3 + j),
                 Q4 = _mm512_maskz_loadu_ps(k, c.q4 + j), Q5 = _mm512_maskz_loadu_ps(k, c.q5 + j);
    const __m512 qx = _mm512_fmadd_ps(Q0, rx, _mm512_fmadd_ps(Q1, ry, _mm512_mul_ps(Q2, rz)));
    const __m512 qy = _mm512_fmadd_ps(Q1, rx, _mm512_fmadd_ps(Q3, ry, _mm512_mul_ps(Q4, rz)));
    const __m512 qz = _mm512_fmadd_ps(Q2, rx, _mm512_fmadd_ps(Q4, ry, _mm512_mul_ps(Q5, rz)));
    const __m512 rqr = _mm512_fmadd_ps(rx, qx, _mm512_fmadd_ps(ry, qy, _mm512_mul_ps(rz, qz)));
    const __m512 radial = _mm512_fmsub_ps(_mm512_mul_ps(m25, rqr), _mm512_mul_ps(inv5, inv2), _mm512_mul_ps(m, inv3));
    ax = _mm512_fmadd_ps(radial, rx, _mm512_fmadd_ps(qx, inv5, ax));
    ay = _mm512_fmadd_ps(radial, ry, _mm512_fmadd_ps(qy, inv5, ay));
    az = _mm512_fmadd_ps(radial, rz, _mm512_fmadd_ps(qz, inv5, az));
    ap = _mm512_add_ps(ap, _mm512_fmadd_ps(m, inv, _mm512_mul_ps(half, _mm512_mul_ps(rqr, inv5))));
  }
  out.a[0] = hsum(ax), out.a[1] = hsum(ay), out.a[2] = hsum(az), out.phi = hsum(ap);
#else
  for (std::size_t j = 0; j < c.n; ++j) {
    const float rx = xi - c.x[j], ry = yi - c.y[j], rz = zi - c.z[j];
    const float r2 = rx * rx + ry * ry + rz * rz + eps2;
    const float inv = 1.0f / std::sqrt(r2), inv2 = inv * inv, inv3 = inv * inv2, inv5 = inv3 * inv2;
    const float qx = c.q0[j] * rx + c.q1[j] * ry + c.q2[j] * rz;
    const float qy = c.q1[j] * rx + c.q3[j] * ry + c.q4[j] * rz;
    const float qz = c.q2[j] * rx + c.q4[j] * ry + c.q5[j] * rz;
    const float rqr = rx * qx + ry * qy + rz * qz;
    const float radial = -c.m[j] * inv3 - 2.5f * rqr * inv5 * inv2;
    out.a[0] += radial * rx + qx * inv5, out.a[1] += radial * ry + qy * inv5, out.a[2] += radial * rz + qz * inv5;
    out.phi += c.m[j] * inv + 0.5f * rqr * inv5;
  }
#endif
  return out;
}

}  // namespace partix::detail
