#pragma once
// A small vector type per instruction set, so that each inner loop is
// written once (box2d's b2FloatW): Avx512<T> (8 doubles or 16 floats),
// Avx2<T> (4 or 8) and Scalar<T> (1). Native<T> is the widest the compile
// flags allow; every back end they allow can be instantiated in the same
// binary, which is how the tests compare them.
//
// What every back end keeps, so that back ends differ only in rsqrt's last
// bits and in how sums are grouped into lanes:
// - +, -, *, /, fma, compares and select are IEEE operations per lane, and
//   fma is fused wherever the target has FMA. Without FMA (Scalar on a
//   baseline x86-64 build) it is a*b + c, rounded twice: a software fma
//   would cost more than the rest of the loop.
// - load(p, tail(k)) reads only the first k lanes and zeroes the others.
// - rsqrt(x) is 0 where !(x > 0) (a pair at r = 0 contributes nothing),
//   elsewhere 1/sqrt(x) to a few units of round-off (measured: 2.4e-16
//   relative in double, 1.3e-7 and 2e-7 in AVX-512's and AVX2's float).
// - hsum adds the lanes in a fixed order, in double, so a result does not
//   depend on threads or on where a block starts.
#include <cmath>
#include <cstddef>

#if defined(__AVX2__) || defined(__AVX512F__)
#include <immintrin.h>
#endif

namespace partix::simd {

// Orders earlier non-temporal stores before anything after (they are
// weakly ordered on x86).
inline void fence() {
#if defined(__AVX2__) || defined(__AVX512F__)
  _mm_sfence();
#endif
}

// The mask of a whole block: loads and selects with it are unmasked.
struct Full {};

template <class V>
using Elem = typename V::value_type;

// Whether the target has FMA instructions (GCC's -mavx512f alone does not
// define __FMA__, yet has them).
#if defined(__FMA__) || defined(__AVX512F__) || defined(__ARM_FEATURE_FMA)
inline constexpr bool kFused = true;
#else
inline constexpr bool kFused = false;
#endif

template <class T>
struct Scalar {
  using value_type = T;
  static constexpr std::size_t kLanes = 1;
  struct Mask {
    bool k;
    friend Mask operator&(Mask a, Mask b) { return {a.k && b.k}; }
    friend Mask operator|(Mask a, Mask b) { return {a.k || b.k}; }
    friend Mask operator!(Mask a) { return {!a.k}; }
  };
  T v;

  static Scalar zero() { return {T(0)}; }
  static Scalar set1(T x) { return {x}; }
  static Scalar load(const T* p) { return {*p}; }
  static Scalar load(const T* p, Mask m) { return {m.k ? *p : T(0)}; }
  static Mask tail(std::size_t left) { return {left > 0}; }
  void store(T* p) const { *p = v; }
  void stream(T* p) const { *p = v; }

  friend Scalar operator+(Scalar a, Scalar b) { return {a.v + b.v}; }
  friend Scalar operator-(Scalar a, Scalar b) { return {a.v - b.v}; }
  friend Scalar operator*(Scalar a, Scalar b) { return {a.v * b.v}; }
  friend Scalar operator/(Scalar a, Scalar b) { return {a.v / b.v}; }
  friend Scalar fma(Scalar a, Scalar b, Scalar c) { return {kFused ? std::fma(a.v, b.v, c.v) : a.v * b.v + c.v}; }
  friend Scalar fnma(Scalar a, Scalar b, Scalar c) { return {kFused ? std::fma(-a.v, b.v, c.v) : c.v - a.v * b.v}; }
  friend Scalar fms(Scalar a, Scalar b, Scalar c) { return {kFused ? std::fma(a.v, b.v, -c.v) : a.v * b.v - c.v}; }
  friend Mask operator<(Scalar a, Scalar b) { return {a.v < b.v}; }
  friend Mask operator<=(Scalar a, Scalar b) { return {a.v <= b.v}; }
  friend Mask operator>(Scalar a, Scalar b) { return {a.v > b.v}; }
  friend Mask operator>=(Scalar a, Scalar b) { return {a.v >= b.v}; }
  friend Scalar select(Mask m, Scalar a, Scalar b) { return m.k ? a : b; }
  friend Scalar rsqrt(Scalar x) { return {x.v > T(0) ? T(1) / std::sqrt(x.v) : T(0)}; }
  friend double hsum(Scalar a) { return static_cast<double>(a.v); }
};

// One Newton step for 1/sqrt(x), h = x/2: y (3/2 - h y^2), which roughly
// squares the relative error.
template <class V>
V newton_rsqrt(V y, V h) {
  return y * fnma(h * y, y, V::set1(Elem<V>(1.5)));
}

template <class T>
struct Avx2;
template <class T>
struct Avx512;

#if defined(__AVX2__) && defined(__FMA__)
// AVX2 compares give all-ones lanes; masks stay in vector registers.
template <>
struct Avx2<double> {
  using value_type = double;
  static constexpr std::size_t kLanes = 4;
  struct Mask {
    __m256d k;
    friend Mask operator&(Mask a, Mask b) { return {_mm256_and_pd(a.k, b.k)}; }
    friend Mask operator|(Mask a, Mask b) { return {_mm256_or_pd(a.k, b.k)}; }
    friend Mask operator!(Mask a) { return {_mm256_xor_pd(a.k, _mm256_castsi256_pd(_mm256_set1_epi64x(-1)))}; }
  };
  __m256d v;

  static Avx2 zero() { return {_mm256_setzero_pd()}; }
  static Avx2 set1(double x) { return {_mm256_set1_pd(x)}; }
  static Avx2 load(const double* p) { return {_mm256_loadu_pd(p)}; }
  // Non-temporal store (p 32-byte aligned); see Avx512<double>::stream.
  void stream(double* p) const { _mm256_stream_pd(p, v); }
  static Avx2 load(const double* p, Mask m) { return {_mm256_maskload_pd(p, _mm256_castpd_si256(m.k))}; }
  static Mask tail(std::size_t left) {
    const auto k = static_cast<long long>(left < kLanes ? left : kLanes);
    return {_mm256_castsi256_pd(_mm256_cmpgt_epi64(_mm256_set1_epi64x(k), _mm256_setr_epi64x(0, 1, 2, 3)))};
  }
  void store(double* p) const { _mm256_storeu_pd(p, v); }

  friend Avx2 operator+(Avx2 a, Avx2 b) { return {_mm256_add_pd(a.v, b.v)}; }
  friend Avx2 operator-(Avx2 a, Avx2 b) { return {_mm256_sub_pd(a.v, b.v)}; }
  friend Avx2 operator*(Avx2 a, Avx2 b) { return {_mm256_mul_pd(a.v, b.v)}; }
  friend Avx2 operator/(Avx2 a, Avx2 b) { return {_mm256_div_pd(a.v, b.v)}; }
  friend Avx2 fma(Avx2 a, Avx2 b, Avx2 c) { return {_mm256_fmadd_pd(a.v, b.v, c.v)}; }
  friend Avx2 fnma(Avx2 a, Avx2 b, Avx2 c) { return {_mm256_fnmadd_pd(a.v, b.v, c.v)}; }
  friend Avx2 fms(Avx2 a, Avx2 b, Avx2 c) { return {_mm256_fmsub_pd(a.v, b.v, c.v)}; }
  friend Mask operator<(Avx2 a, Avx2 b) { return {_mm256_cmp_pd(a.v, b.v, _CMP_LT_OQ)}; }
  friend Mask operator<=(Avx2 a, Avx2 b) { return {_mm256_cmp_pd(a.v, b.v, _CMP_LE_OQ)}; }
  friend Mask operator>(Avx2 a, Avx2 b) { return {_mm256_cmp_pd(a.v, b.v, _CMP_GT_OQ)}; }
  friend Mask operator>=(Avx2 a, Avx2 b) { return {_mm256_cmp_pd(a.v, b.v, _CMP_GE_OQ)}; }
  friend Avx2 select(Mask m, Avx2 a, Avx2 b) { return {_mm256_blendv_pd(b.v, a.v, m.k)}; }
  // AVX2 has no double-precision estimate. sqrt and a division (<= 1.5
  // ulp) beat an exponent-halving guess refined by four Newton steps
  // (~2 ulp) here: 0.93 against 1.17 ns a pair (particle-particle), 1.2
  // against 1.7 (particle-cell), the divider running beside the FMA ports.
  // (A float estimate of the converted value is no faster and fails
  // outside float's range, r^2 > 3e38.)
  friend Avx2 rsqrt(Avx2 x) { return select(x > zero(), set1(1.0) / Avx2{_mm256_sqrt_pd(x.v)}, zero()); }
  friend double hsum(Avx2 a) {
    alignas(32) double l[4];
    _mm256_store_pd(l, a.v);
    return (l[0] + l[1]) + (l[2] + l[3]);
  }
};

template <>
struct Avx2<float> {
  using value_type = float;
  static constexpr std::size_t kLanes = 8;
  struct Mask {
    __m256 k;
    friend Mask operator&(Mask a, Mask b) { return {_mm256_and_ps(a.k, b.k)}; }
    friend Mask operator|(Mask a, Mask b) { return {_mm256_or_ps(a.k, b.k)}; }
    friend Mask operator!(Mask a) { return {_mm256_xor_ps(a.k, _mm256_castsi256_ps(_mm256_set1_epi32(-1)))}; }
  };
  __m256 v;

  static Avx2 zero() { return {_mm256_setzero_ps()}; }
  static Avx2 set1(float x) { return {_mm256_set1_ps(x)}; }
  static Avx2 load(const float* p) { return {_mm256_loadu_ps(p)}; }
  static Avx2 load(const float* p, Mask m) { return {_mm256_maskload_ps(p, _mm256_castps_si256(m.k))}; }
  static Mask tail(std::size_t left) {
    const auto k = static_cast<int>(left < kLanes ? left : kLanes);
    return {_mm256_castsi256_ps(_mm256_cmpgt_epi32(_mm256_set1_epi32(k), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7)))};
  }
  void store(float* p) const { _mm256_storeu_ps(p, v); }

  friend Avx2 operator+(Avx2 a, Avx2 b) { return {_mm256_add_ps(a.v, b.v)}; }
  friend Avx2 operator-(Avx2 a, Avx2 b) { return {_mm256_sub_ps(a.v, b.v)}; }
  friend Avx2 operator*(Avx2 a, Avx2 b) { return {_mm256_mul_ps(a.v, b.v)}; }
  friend Avx2 operator/(Avx2 a, Avx2 b) { return {_mm256_div_ps(a.v, b.v)}; }
  friend Avx2 fma(Avx2 a, Avx2 b, Avx2 c) { return {_mm256_fmadd_ps(a.v, b.v, c.v)}; }
  friend Avx2 fnma(Avx2 a, Avx2 b, Avx2 c) { return {_mm256_fnmadd_ps(a.v, b.v, c.v)}; }
  friend Avx2 fms(Avx2 a, Avx2 b, Avx2 c) { return {_mm256_fmsub_ps(a.v, b.v, c.v)}; }
  friend Mask operator<(Avx2 a, Avx2 b) { return {_mm256_cmp_ps(a.v, b.v, _CMP_LT_OQ)}; }
  friend Mask operator<=(Avx2 a, Avx2 b) { return {_mm256_cmp_ps(a.v, b.v, _CMP_LE_OQ)}; }
  friend Mask operator>(Avx2 a, Avx2 b) { return {_mm256_cmp_ps(a.v, b.v, _CMP_GT_OQ)}; }
  friend Mask operator>=(Avx2 a, Avx2 b) { return {_mm256_cmp_ps(a.v, b.v, _CMP_GE_OQ)}; }
  friend Avx2 select(Mask m, Avx2 a, Avx2 b) { return {_mm256_blendv_ps(b.v, a.v, m.k)}; }
  // The 12-bit estimate and one step: ~2e-7, a few float roundings.
  friend Avx2 rsqrt(Avx2 x) {
    const Avx2 y = newton_rsqrt(Avx2{_mm256_rsqrt_ps(x.v)}, set1(0.5f) * x);
    return select(x > zero(), y, zero());
  }
  // Four double partial sums over lanes k % 4, as in Avx512<float>.
  friend double hsum(Avx2 a) {
    alignas(32) float l[8];
    _mm256_store_ps(l, a.v);
    double s[4] = {0, 0, 0, 0};
    for (int k = 0; k < 8; ++k) s[k & 3] += l[k];
    return (s[0] + s[1]) + (s[2] + s[3]);
  }
};
#endif

#if defined(__AVX512F__)
// AVX-512 compares give bit masks (k registers), free to combine.
template <>
struct Avx512<double> {
  using value_type = double;
  static constexpr std::size_t kLanes = 8;
  struct Mask {
    __mmask8 k;
    friend Mask operator&(Mask a, Mask b) { return {static_cast<__mmask8>(a.k & b.k)}; }
    friend Mask operator|(Mask a, Mask b) { return {static_cast<__mmask8>(a.k | b.k)}; }
    friend Mask operator!(Mask a) { return {static_cast<__mmask8>(~a.k)}; }
  };
  __m512d v;

  static Avx512 zero() { return {_mm512_setzero_pd()}; }
  static Avx512 set1(double x) { return {_mm512_set1_pd(x)}; }
  static Avx512 load(const double* p) { return {_mm512_loadu_pd(p)}; }
  static Avx512 load(const double* p, Mask m) { return {_mm512_maskz_loadu_pd(m.k, p)}; }
  static Mask tail(std::size_t left) { return {static_cast<__mmask8>(left >= kLanes ? 0xFF : (1u << left) - 1)}; }
  void store(double* p) const { _mm512_storeu_pd(p, v); }
  // Non-temporal store (p 64-byte aligned): bypasses the cache, and does
  // not read the line first. Follow a run of them with fence().
  void stream(double* p) const { _mm512_stream_pd(p, v); }

  friend Avx512 operator+(Avx512 a, Avx512 b) { return {_mm512_add_pd(a.v, b.v)}; }
  friend Avx512 operator-(Avx512 a, Avx512 b) { return {_mm512_sub_pd(a.v, b.v)}; }
  friend Avx512 operator*(Avx512 a, Avx512 b) { return {_mm512_mul_pd(a.v, b.v)}; }
  friend Avx512 operator/(Avx512 a, Avx512 b) { return {_mm512_div_pd(a.v, b.v)}; }
  friend Avx512 fma(Avx512 a, Avx512 b, Avx512 c) { return {_mm512_fmadd_pd(a.v, b.v, c.v)}; }
  friend Avx512 fnma(Avx512 a, Avx512 b, Avx512 c) { return {_mm512_fnmadd_pd(a.v, b.v, c.v)}; }
  friend Avx512 fms(Avx512 a, Avx512 b, Avx512 c) { return {_mm512_fmsub_pd(a.v, b.v, c.v)}; }
  friend Mask operator<(Avx512 a, Avx512 b) { return {_mm512_cmp_pd_mask(a.v, b.v, _CMP_LT_OQ)}; }
  friend Mask operator<=(Avx512 a, Avx512 b) { return {_mm512_cmp_pd_mask(a.v, b.v, _CMP_LE_OQ)}; }
  friend Mask operator>(Avx512 a, Avx512 b) { return {_mm512_cmp_pd_mask(a.v, b.v, _CMP_GT_OQ)}; }
  friend Mask operator>=(Avx512 a, Avx512 b) { return {_mm512_cmp_pd_mask(a.v, b.v, _CMP_GE_OQ)}; }
  friend Avx512 select(Mask m, Avx512 a, Avx512 b) { return {_mm512_mask_blend_pd(m.k, b.v, a.v)}; }
  // The 14-bit estimate and two steps: ~1e-16, as sqrt and a division,
  // at a fraction of their cost. (maskz: the unmasked intrinsic trips GCC
  // 12's maybe-uninitialized.)
  friend Avx512 rsqrt(Avx512 x) {
    const Avx512 h = set1(0.5) * x;
    const Avx512 y = newton_rsqrt(newton_rsqrt(Avx512{_mm512_maskz_rsqrt14_pd(0xFF, x.v)}, h), h);
    return select(x > zero(), y, zero());
  }
  // Pairwise (the intrinsic reduce trips GCC 12's maybe-uninitialized).
  friend double hsum(Avx512 a) {
    alignas(64) double l[8];
    _mm512_store_pd(l, a.v);
    return ((l[0] + l[1]) + (l[2] + l[3])) + ((l[4] + l[5]) + (l[6] + l[7]));
  }
};

template <>
struct Avx512<float> {
  using value_type = float;
  static constexpr std::size_t kLanes = 16;
  struct Mask {
    __mmask16 k;
    friend Mask operator&(Mask a, Mask b) { return {static_cast<__mmask16>(a.k & b.k)}; }
    friend Mask operator|(Mask a, Mask b) { return {static_cast<__mmask16>(a.k | b.k)}; }
    friend Mask operator!(Mask a) { return {static_cast<__mmask16>(~a.k)}; }
  };
  __m512 v;

  static Avx512 zero() { return {_mm512_setzero_ps()}; }
  static Avx512 set1(float x) { return {_mm512_set1_ps(x)}; }
  static Avx512 load(const float* p) { return {_mm512_loadu_ps(p)}; }
  static Avx512 load(const float* p, Mask m) { return {_mm512_maskz_loadu_ps(m.k, p)}; }
  static Mask tail(std::size_t left) { return {static_cast<__mmask16>(left >= kLanes ? 0xFFFF : (1u << left) - 1)}; }
  void store(float* p) const { _mm512_storeu_ps(p, v); }

  friend Avx512 operator+(Avx512 a, Avx512 b) { return {_mm512_add_ps(a.v, b.v)}; }
  friend Avx512 operator-(Avx512 a, Avx512 b) { return {_mm512_sub_ps(a.v, b.v)}; }
  friend Avx512 operator*(Avx512 a, Avx512 b) { return {_mm512_mul_ps(a.v, b.v)}; }
  friend Avx512 operator/(Avx512 a, Avx512 b) { return {_mm512_div_ps(a.v, b.v)}; }
  friend Avx512 fma(Avx512 a, Avx512 b, Avx512 c) { return {_mm512_fmadd_ps(a.v, b.v, c.v)}; }
  friend Avx512 fnma(Avx512 a, Avx512 b, Avx512 c) { return {_mm512_fnmadd_ps(a.v, b.v, c.v)}; }
  friend Avx512 fms(Avx512 a, Avx512 b, Avx512 c) { return {_mm512_fmsub_ps(a.v, b.v, c.v)}; }
  friend Mask operator<(Avx512 a, Avx512 b) { return {_mm512_cmp_ps_mask(a.v, b.v, _CMP_LT_OQ)}; }
  friend Mask operator<=(Avx512 a, Avx512 b) { return {_mm512_cmp_ps_mask(a.v, b.v, _CMP_LE_OQ)}; }
  friend Mask operator>(Avx512 a, Avx512 b) { return {_mm512_cmp_ps_mask(a.v, b.v, _CMP_GT_OQ)}; }
  friend Mask operator>=(Avx512 a, Avx512 b) { return {_mm512_cmp_ps_mask(a.v, b.v, _CMP_GE_OQ)}; }
  friend Avx512 select(Mask m, Avx512 a, Avx512 b) { return {_mm512_mask_blend_ps(m.k, b.v, a.v)}; }
  // The 14-bit estimate and one step: ~1e-8, below float round-off.
  friend Avx512 rsqrt(Avx512 x) {
    const Avx512 y = newton_rsqrt(Avx512{_mm512_maskz_rsqrt14_ps(0xFFFF, x.v)}, set1(0.5f) * x);
    return select(x > zero(), y, zero());
  }
  // Four double partial sums over lanes k % 4, then pairwise.
  friend double hsum(Avx512 a) {
    alignas(64) float l[16];
    _mm512_store_ps(l, a.v);
    double s[4] = {0, 0, 0, 0};
    for (int k = 0; k < 16; ++k) s[k & 3] += l[k];
    return (s[0] + s[1]) + (s[2] + s[3]);
  }
};
#endif

#if defined(__AVX512F__)
template <class T>
using Native = Avx512<T>;
#elif defined(__AVX2__) && defined(__FMA__)
template <class T>
using Native = Avx2<T>;
#else
template <class T>
using Native = Scalar<T>;
#endif

template <class V>
V load(const Elem<V>* p, Full) {
  return V::load(p);
}
template <class V>
V load(const Elem<V>* p, typename V::Mask m) {
  return V::load(p, m);
}
// a where the mask is on, 0 elsewhere.
template <class V>
V keep(Full, V a) {
  return a;
}
template <class V>
V keep(typename V::Mask m, V a) {
  return select(m, a, V::zero());
}

// body(j, mask) for each block of V::kLanes from 0, the last one masked
// (Full on whole blocks, so only the tail pays for masking).
template <class V, class Body>
void for_each_block(std::size_t n, Body&& body) {
  std::size_t j = 0;
  for (; j + V::kLanes <= n; j += V::kLanes) body(j, Full{});
  if (j < n) body(j, V::tail(n - j));
}

}  // namespace partix::simd
