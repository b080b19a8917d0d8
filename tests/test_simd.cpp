// The vector back ends against the scalar one on the same inputs: the
// wrapper's operations lane by lane, and the kernels written over it (the
// gravity sums in double and in the mixed mode's float, the boids lane
// sums), for list lengths 0..17 (every tail of 16 float lanes) and longer.
#include <gtest/gtest.h>
#include <sys/mman.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <utility>
#include <vector>

#include "core/simd.hpp"
#include "forces/boids_rules.hpp"
#include "forces/gravity_sums.hpp"

namespace partix {
namespace {

// Every back end this build compiles; Scalar itself is in the lists so a
// scalar-only build still checks the kernels' tails against references.
using Doubles = ::testing::Types<simd::Scalar<double>
#if defined(__AVX2__) && defined(__FMA__)
                                 ,
                                 simd::Avx2<double>
#endif
#if defined(__AVX512F__)
                                 ,
                                 simd::Avx512<double>
#endif
                                 >;
using All = ::testing::Types<simd::Scalar<double>, simd::Scalar<float>
#if defined(__AVX2__) && defined(__FMA__)
                             ,
                             simd::Avx2<double>, simd::Avx2<float>
#endif
#if defined(__AVX512F__)
                             ,
                             simd::Avx512<double>, simd::Avx512<float>
#endif
                             >;

template <class V>
std::array<simd::Elem<V>, V::kLanes> lanes(V v) {
  std::array<simd::Elem<V>, V::kLanes> l;
  v.store(l.data());
  return l;
}

// Unit round-off of T.
template <class T>
constexpr double kU = std::numeric_limits<T>::epsilon() / 2;

// Two sums of the same n terms, each term within a few ulp on either side
// (the rsqrt refinements differ), grouped differently: each is within
// (n - 1) u sum|t| of the exact sum, so (2 n + 32) u sum|t| bounds their
// difference whatever the grouping. A term lost or counted twice in a tail
// is ~sum|t| / n, orders of magnitude above it for these n.
template <class T>
double sum_tolerance(std::size_t n, double abs_sum) {
  return (2.0 * static_cast<double>(n) + 32.0) * kU<T> * abs_sum;
}

template <class V>
class SimdOps : public ::testing::Test {};
TYPED_TEST_SUITE(SimdOps, All);

// IEEE operations give the same bits in every lane as in Scalar.
TYPED_TEST(SimdOps, ArithmeticComparesAndSelectsMatchScalarExactly) {
  using V = TypeParam;
  using T = simd::Elem<V>;
  using S = simd::Scalar<T>;
  constexpr std::size_t W = V::kLanes;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<T> u(T(-2), T(2));
  for (int rep = 0; rep < 200; ++rep) {
    std::array<T, W> a, b, c;
    for (std::size_t i = 0; i < W; ++i) a[i] = u(rng), b[i] = i % 3 == 0 ? a[i] : u(rng), c[i] = u(rng);
    const V va = V::load(a.data()), vb = V::load(b.data()), vc = V::load(c.data());
    auto expect = [&](V got, auto op, const char* what) {
      const auto l = lanes(got);
      for (std::size_t i = 0; i < W; ++i) EXPECT_EQ(l[i], op(S{a[i]}, S{b[i]}, S{c[i]}).v) << what << " lane " << i;
    };
    expect(
        va + vb, [](S x, S y, S) { return x + y; }, "+");
    expect(
        va - vb, [](S x, S y, S) { return x - y; }, "-");
    expect(
        va * vb, [](S x, S y, S) { return x * y; }, "*");
    expect(
        va / vc, [](S x, S, S z) { return x / z; }, "/");
    expect(
        fma(va, vb, vc), [](S x, S y, S z) { return fma(x, y, z); }, "fma");
    expect(
        fnma(va, vb, vc), [](S x, S y, S z) { return fnma(x, y, z); }, "fnma");
    expect(
        fms(va, vb, vc), [](S x, S y, S z) { return fms(x, y, z); }, "fms");
    expect(
        select((va < vb) | !(vb >= vc), va, vc), [](S x, S y, S z) { return select((x < y) | !(y >= z), x, z); },
        "select < | !>=");
    expect(
        select((va <= vb) & (vc > vb), vb, vc), [](S x, S y, S z) { return select((x <= y) & (z > y), y, z); },
        "select <= & >");
    if (simd::kFused) {
      const auto l = lanes(fma(va, vb, vc));
      for (std::size_t i = 0; i < W; ++i) EXPECT_EQ(l[i], std::fma(a[i], b[i], c[i])) << "fma is fused";
    }
  }
}

TYPED_TEST(SimdOps, RsqrtIsRefinedAndZeroWhereNotPositive) {
  using V = TypeParam;
  using T = simd::Elem<V>;
  constexpr std::size_t W = V::kLanes;
  // The refinements measure 2.2 u (double) and 3.3 u (AVX2 float).
  const double bound = 8.0 * kU<T>;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> e(-60.0, 60.0);
  double worst = 0.0;
  for (int rep = 0; rep < 2000; ++rep) {
    std::array<T, W> x;
    for (auto& v : x) v = static_cast<T>(std::exp2(e(rng)));
    const auto y = lanes(rsqrt(V::load(x.data())));
    for (std::size_t i = 0; i < W; ++i) {
      const long double ref = 1.0L / std::sqrt(static_cast<long double>(x[i]));
      worst = std::max(worst, static_cast<double>(std::fabs((y[i] - ref) / ref)));
    }
  }
  EXPECT_LE(worst, bound);
  std::array<T, W> special;
  for (std::size_t i = 0; i < W; ++i)
    special[i] = i % 3 == 0 ? T(0) : i % 3 == 1 ? T(-1) : std::numeric_limits<T>::quiet_NaN();
  for (T v : lanes(rsqrt(V::load(special.data())))) EXPECT_EQ(v, T(0));
}

// Small integers sum exactly in any order.
TYPED_TEST(SimdOps, HorizontalSumIsExactOnIntegers) {
  using V = TypeParam;
  using T = simd::Elem<V>;
  std::array<T, V::kLanes> x;
  double exact = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = static_cast<T>(3 * i + 1), exact += 3.0 * i + 1.0;
  EXPECT_EQ(hsum(V::load(x.data())), exact);
}

// A masked load of the last k values of a buffer that ends at an unreadable
// page: it reads the k lanes, zeroes the rest, and touches nothing beyond.
TYPED_TEST(SimdOps, TailLoadsReadOnlyTheirLanes) {
  using V = TypeParam;
  using T = simd::Elem<V>;
  const auto page = static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
  void* mem = mmap(nullptr, 2 * page, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  ASSERT_NE(mem, MAP_FAILED);
  ASSERT_EQ(mprotect(static_cast<char*>(mem) + page, page, PROT_NONE), 0);
  T* end = reinterpret_cast<T*>(static_cast<char*>(mem) + page);
  for (std::size_t k = 0; k <= V::kLanes; ++k) {
    T* p = end - k;
    for (std::size_t i = 0; i < k; ++i) p[i] = static_cast<T>(i + 1);
    const auto l = lanes(V::load(p, V::tail(k)));
    for (std::size_t i = 0; i < V::kLanes; ++i) EXPECT_EQ(l[i], i < k ? static_cast<T>(i + 1) : T(0)) << k;
  }
  munmap(mem, 2 * page);
}

// Sources around a target at the origin; the first `at_target` of them
// sit exactly on it.
template <class T>
struct Sources {
  std::vector<T> x, y, z, m, q[6];
  Sources(std::size_t n, std::size_t at_target, double r_min, std::mt19937_64& rng) {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (std::size_t j = 0; j < n; ++j) {
      double p[3] = {0, 0, 0};
      while (j >= at_target) {
        for (double& c : p) c = 3.0 * u(rng);
        if (p[0] * p[0] + p[1] * p[1] + p[2] * p[2] > r_min * r_min) break;
      }
      x.push_back(static_cast<T>(p[0])), y.push_back(static_cast<T>(p[1])), z.push_back(static_cast<T>(p[2]));
      m.push_back(static_cast<T>(1.0 + 0.5 * u(rng)));
      for (auto& c : q) c.push_back(static_cast<T>(0.05 * u(rng)));
    }
  }
  detail::CellList<T> cells() const {
    return {x.data(),    y.data(),    z.data(),    m.data(),    q[0].data(), q[1].data(),
            q[2].data(), q[3].data(), q[4].data(), q[5].data(), x.size()};
  }
  // sum |term| of the acceleration (m / r^2, with the quadrupole's share
  // bounded by 10 |Q| / r^4) and of the potential.
  std::pair<double, double> scales(double eps2) const {
    double sa = 0.0, sp = 0.0;
    for (std::size_t j = 0; j < x.size(); ++j) {
      const double r2 = double(x[j]) * x[j] + double(y[j]) * y[j] + double(z[j]) * z[j] + eps2;
      if (r2 == 0.0) continue;
      double qmax = 0.0;
      for (const auto& c : q) qmax = std::max(qmax, std::fabs(double(c[j])));
      sa += (m[j] + 10.0 * qmax / r2) / r2, sp += (m[j] + 10.0 * qmax / r2) / std::sqrt(r2);
    }
    return {sa, sp};
  }
};

void expect_near(const detail::GravitySum& got, const detail::GravitySum& ref, double ta, double tp, const char* what) {
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(got.a[c], ref.a[c], ta) << what << " a" << c;
  EXPECT_NEAR(got.phi, ref.phi, tp) << what << " phi";
}

template <class V>
class GravitySums : public ::testing::Test {};
TYPED_TEST_SUITE(GravitySums, All);

// Every tail length, with and without masses and softening; sources on the
// target (r^2 = 0 without softening) contribute nothing.
TYPED_TEST(GravitySums, ParticleSumsMatchScalarForEveryLength) {
  using V = TypeParam;
  using T = simd::Elem<V>;
  using S = simd::Scalar<T>;
  std::mt19937_64 rng(11);
  for (std::size_t n : {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 100, 1000})
    for (double eps2 : {0.0, 1e-3}) {
      const std::size_t at_target = eps2 == 0.0 ? std::min<std::size_t>(n, 3) : 0;
      const Sources<T> s(n, at_target, 0.1, rng);
      const auto [sa, sp] = s.scales(eps2);
      const T e = static_cast<T>(eps2);
      for (const T* m : {s.m.data(), static_cast<const T*>(nullptr)}) {
        const auto got = detail::sum_points<V>(s.x.data(), s.y.data(), s.z.data(), m, n, T(0), T(0), T(0), e);
        const auto ref = detail::sum_points<S>(s.x.data(), s.y.data(), s.z.data(), m, n, T(0), T(0), T(0), e);
        const double k_m = m ? 1.0 : 2.0;  // masses are >= 1/2
        expect_near(got, ref, sum_tolerance<T>(n, k_m * sa), sum_tolerance<T>(n, k_m * sp), m ? "masses" : "unit");
        // Without the coincident sources, Scalar gives the same bits (their
        // terms are exact zeros).
        const auto k = at_target;
        const auto rest = detail::sum_points<S>(s.x.data() + k, s.y.data() + k, s.z.data() + k, m ? m + k : m, n - k,
                                                T(0), T(0), T(0), e);
        for (int c = 0; c < 3; ++c) EXPECT_EQ(ref.a[c], rest.a[c]) << n;
        EXPECT_EQ(ref.phi, rest.phi) << n;
      }
    }
}

TYPED_TEST(GravitySums, CellSumsMatchScalarForEveryLength) {
  using V = TypeParam;
  using T = simd::Elem<V>;
  std::mt19937_64 rng(13);
  for (std::size_t n : {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 100, 1000}) {
    const Sources<T> s(n, 0, 1.0, rng);
    const auto [sa, sp] = s.scales(1e-4);
    const auto got = detail::sum_cells<V>(s.cells(), T(0), T(0), T(0), T(1e-4));
    const auto ref = detail::sum_cells<simd::Scalar<T>>(s.cells(), T(0), T(0), T(0), T(1e-4));
    expect_near(got, ref, sum_tolerance<T>(n, sa), sum_tolerance<T>(n, sp), "cells");
  }
}

// Candidates around an agent, the agent itself among them, one more agent
// on top of it (d = 0) and the rest within 1.5 radii.
struct Candidates {
  std::vector<double> x, y, z, vx, vy, vz;
  Candidates(std::size_t n, const double xi[3], const double vi[3], std::mt19937_64& rng) {
    std::uniform_real_distribution<double> u(-1.5, 1.5);
    for (std::size_t j = 0; j < n; ++j) {
      const bool self = j == n / 2, twin = j == n / 3 && n > 2;
      for (int c = 0; c < 3; ++c) (c == 0 ? x : c == 1 ? y : z).push_back(self || twin ? xi[c] : xi[c] + u(rng));
      for (int c = 0; c < 3; ++c) (c == 0 ? vx : c == 1 ? vy : vz).push_back(self ? vi[c] : u(rng));
    }
  }
  detail::CandidateView view() const {
    return {x.data(), y.data(), z.data(), vx.data(), vy.data(), vz.data(), x.size()};
  }
};

// The generic path's rules (seen, add_neighbour) over every candidate but
// the agent itself, and sum |term| for the tolerances.
detail::RuleSums reference(const detail::RuleParams& p, const double xi[3], const double vi[3], const Candidates& c,
                           detail::RuleSums& scale) {
  detail::RuleSums m;
  const double speed2 = vi[0] * vi[0] + vi[1] * vi[1] + vi[2] * vi[2], c2v2 = p.c2 * speed2;
  for (std::size_t j = 0; j < c.x.size(); ++j) {
    if (j == c.x.size() / 2) continue;
    const double dx = c.x[j] - xi[0], dy = c.y[j] - xi[1], dz = c.z[j] - xi[2], d2 = dx * dx + dy * dy + dz * dz;
    if (d2 > p.r2) continue;
    if (p.fov && speed2 > 0.0 && !detail::seen(p, c2v2, vi[0] * dx + vi[1] * dy + vi[2] * dz, d2)) continue;
    detail::add_neighbour(p, m, dx, dy, dz, d2, c.vx[j], c.vy[j], c.vz[j]);
    detail::add_neighbour(p, scale, std::fabs(dx), std::fabs(dy), std::fabs(dz), d2, std::fabs(c.vx[j]),
                          std::fabs(c.vy[j]), std::fabs(c.vz[j]));
  }
  return m;
}

void expect_sums(const detail::RuleSums& got, const detail::RuleSums& ref, const detail::RuleSums& scale,
                 const double vi[3], std::size_t n, const char* what) {
  EXPECT_EQ(got.count, ref.count) << what << " n " << n;
  for (int c = 0; c < 3; ++c) {
    // Minus the separation sum's sign, scale.sep holds -sum |d| / d^2.
    EXPECT_NEAR(got.v[c], ref.v[c], sum_tolerance<double>(n, scale.v[c] + std::fabs(vi[c]))) << what << n;
    EXPECT_NEAR(got.d[c], ref.d[c], sum_tolerance<double>(n, scale.d[c])) << what << n;
    EXPECT_NEAR(got.sep[c], ref.sep[c], sum_tolerance<double>(n, -scale.sep[c])) << what << n;
  }
}

template <class V>
class BoidsLanes : public ::testing::Test {};
TYPED_TEST_SUITE(BoidsLanes, Doubles);

// All three field-of-view modes (all around, front only, all but a cone
// behind): the same neighbours in every back end (the masks are exact) and
// sums that differ only in their grouping.
TYPED_TEST(BoidsLanes, RuleSumsMatchScalarAndTheGenericRules) {
  using V = TypeParam;
  std::mt19937_64 rng(17);
  const double xi[3] = {5.0, -2.0, 0.5}, vi[3] = {0.6, -0.3, 0.9};
  const detail::RuleParams modes[] = {
      {1.0, 0.16, 1.0, false, false}, {1.0, 0.16, 0.25, true, true}, {1.0, 0.16, 0.25, true, false}};
  for (const auto& p : modes)
    for (std::size_t n : {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 200}) {
      const Candidates c(n, xi, vi, rng);
      detail::RuleSums got, scalar, scale;
      detail::sum_candidates<V>(p, xi, vi, c.view(), got);
      detail::sum_candidates<simd::Scalar<double>>(p, xi, vi, c.view(), scalar);
      const detail::RuleSums ref = reference(p, xi, vi, c, scale);
      expect_sums(got, scalar, scale, vi, n, "vs scalar ");
      expect_sums(scalar, ref, scale, vi, n, "scalar vs generic ");
    }
}

}  // namespace
}  // namespace partix
