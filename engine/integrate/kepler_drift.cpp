#include "kepler_drift.hpp"

#include <cmath>
#include <limits>
#include <numbers>

namespace partix::detail {
namespace {

struct Stumpff {
  double c0, c1, c2, c3;
};

// c_k(z) = sum_j (-z)^j / (2j + k)!. The series converges fast for
// |z| <= 0.1; larger arguments are quartered until they get there and the
// values brought back by the quadrupling formulas (Danby), which keeps full
// precision where cos and sin of sqrt(z) would cancel.
Stumpff stumpff(double z) {
  int quarterings = 0;
  while (std::abs(z) > 0.1) {
    z *= 0.25;
    ++quarterings;
  }
  // Reciprocals (2j+3)(2j+4) and (2j+4)(2j+5) as products: the series is
  // most of the drift's time, and division costs several multiplications.
  constexpr double k12 = 1.0 / 12, k30 = 1.0 / 30, k56 = 1.0 / 56, k90 = 1.0 / 90, k132 = 1.0 / 132, k182 = 1.0 / 182,
                   k240 = 1.0 / 240;
  constexpr double k20 = 1.0 / 20, k42 = 1.0 / 42, k72 = 1.0 / 72, k110 = 1.0 / 110, k156 = 1.0 / 156, k210 = 1.0 / 210,
                   k272 = 1.0 / 272;
  // Only the terms that matter at this |z| (each term k is about
  // 2 z^k / (2k + 2)! of the first): short drifts, the common case, need
  // four instead of eight.
  double c2, c3;
  const double az = std::abs(z);
  if (az < 1e-5) {
    c2 = 0.5 * (1.0 - z * k12 * (1.0 - z * k30 * (1.0 - z * k56)));
    c3 = (1.0 / 6.0) * (1.0 - z * k20 * (1.0 - z * k42 * (1.0 - z * k72)));
  } else if (az < 1e-3) {
    c2 = 0.5 * (1.0 - z * k12 * (1.0 - z * k30 * (1.0 - z * k56 * (1.0 - z * k90))));
    c3 = (1.0 / 6.0) * (1.0 - z * k20 * (1.0 - z * k42 * (1.0 - z * k72 * (1.0 - z * k110))));
  } else {
    c2 = 0.5 *
         (1.0 -
          z * k12 *
              (1.0 -
               z * k30 * (1.0 - z * k56 * (1.0 - z * k90 * (1.0 - z * k132 * (1.0 - z * k182 * (1.0 - z * k240)))))));
    c3 = (1.0 / 6.0) *
         (1.0 -
          z * k20 *
              (1.0 -
               z * k42 * (1.0 - z * k72 * (1.0 - z * k110 * (1.0 - z * k156 * (1.0 - z * k210 * (1.0 - z * k272)))))));
  }
  Stumpff s{1.0 - z * c2, 1.0 - z * c3, c2, c3};
  for (int k = 0; k < quarterings; ++k) {
    const Stumpff q = s;
    s.c3 = 0.25 * (q.c2 + q.c0 * q.c3);
    s.c2 = 0.5 * q.c1 * q.c1;
    s.c1 = q.c0 * q.c1;
    s.c0 = 2.0 * q.c0 * q.c0 - 1.0;
  }
  return s;
}

// The universal functions G_k(beta, X) = X^k c_k(beta X^2).
struct Universal {
  double g0, g1, g2, g3;
};
Universal universal(double beta, double x) {
  const Stumpff s = stumpff(beta * x * x);
  return {s.c0, x * s.c1, x * x * s.c2, x * x * x * s.c3};
}

}  // namespace

int kepler_drift(double mu, double dt, std::array<double, 3>& r, std::array<double, 3>& v) {
  if (dt == 0.0) return 0;
  if (!(mu > 0.0)) {
    for (int c = 0; c < 3; ++c) r[c] += dt * v[c];
    return 0;
  }
  const double r0 = std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
  const double inv_r0 = 1.0 / r0;
  const double v2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
  const double eta0 = r[0] * v[0] + r[1] * v[1] + r[2] * v[2];
  const double beta = 2.0 * mu * inv_r0 - v2;  // mu / a: positive on a bound orbit
  const double zeta0 = mu - beta * r0;
  // Whole periods of a bound orbit are the identity.
  constexpr double k2pi = 2.0 * std::numbers::pi;
  if (beta > 0.0 && dt * dt * beta * beta * beta > k2pi * k2pi * mu * mu) {
    const double period = k2pi * mu / (beta * std::sqrt(beta));
    if (std::abs(dt) > period) dt = std::fmod(dt, period);
  }
  // Kepler's equation in X, f(X) = r0 G1 + eta0 G2 + mu G3 - dt, rises
  // monotonically (f' = r > 0), so a bracket [lo, hi] keeps every iterate
  // honest. One orbit of an ellipse is X = 2 pi / sqrt(beta).
  // The far end of the bracket is found only when an iterate needs it.
  constexpr double kInf = std::numeric_limits<double>::infinity();
  double lo = dt > 0.0 ? 0.0 : -kInf, hi = dt > 0.0 ? kInf : 0.0;
  auto f_at = [&](double x) {
    const Universal g = universal(beta, x);
    return r0 * g.g1 + eta0 * g.g2 + mu * g.g3 - dt;
  };
  const double sign = dt > 0.0 ? 1.0 : -1.0;
  auto close_bracket = [&] {
    if (std::isfinite(lo) && std::isfinite(hi)) return;
    double far = beta > 0.0 ? sign * k2pi / std::sqrt(beta) : 2.0 * dt * inv_r0;
    if (!(beta > 0.0))
      for (int k = 0; k < 200 && sign * f_at(far) < 0.0; ++k) far *= 2.0;
    (dt > 0.0 ? hi : lo) = far;
  };
  // Start from the expansion of r(t) about t = 0.
  // Start from the series of X(t) (t = r0 X + eta0 X^2 / 2 + zeta0 X^3 / 6
  // + ..., inverted): its error is O(dt^4), so a short drift converges in
  // one step of a cubic iteration.
  const double t_r0 = dt * inv_r0, w = t_r0 * inv_r0;
  double x = t_r0 * (1.0 - 0.5 * eta0 * w + (3.0 * eta0 * eta0 - r0 * zeta0) * w * w * (1.0 / 6.0));
  if (!(x > lo && x < hi)) {
    close_bracket();
    if (!(x > lo && x < hi)) x = 0.5 * (lo + hi);
  }
  int it = 0;
  for (; it < 100; ++it) {
    const Universal g = universal(beta, x);
    const double f = r0 * g.g1 + eta0 * g.g2 + mu * g.g3 - dt;
    if (f == 0.0) break;
    (f < 0.0 ? lo : hi) = x;
    const double fp = r0 * g.g0 + eta0 * g.g1 + mu * g.g2;
    const double fpp = eta0 * g.g0 + zeta0 * g.g1;
    // Halley's step (cubic, one division); where it leaves the bracket,
    // Laguerre's (n = 5; Conway 1986), which converges from far away where
    // Newton's and Halley's overshoot on eccentric orbits.
    double next = x - 2.0 * f * fp / (2.0 * fp * fp - f * fpp);
    if (!(next > lo && next < hi)) {
      const double root = std::sqrt(std::abs(16.0 * fp * fp - 20.0 * f * fpp));
      next = x - 5.0 * f / (fp + (fp >= 0.0 ? root : -root));
    }
    bool bisected = false;
    if (!(next > lo && next < hi) || !(std::abs(f) <= std::abs(dt))) {
      close_bracket();
      next = 0.5 * (lo + hi);
      bisected = true;
    }
    // Both iterations converge cubically: near the root the error left
    // after a step d is about C d^3, C = (f''/2f')^2 - f'''/6f' (Halley's
    // constant), and once that is below rounding the new iterate is final,
    // one evaluation fewer than waiting for a step below rounding. The
    // estimate holds only near the root (d under 1e-3 of X).
    const double step = std::abs(next - x);
    const double fppp = zeta0 * g.g0 - beta * eta0 * g.g1;
    const double k = fpp / (2.0 * fp);
    const double c = std::abs(k * k - fppp / (6.0 * fp));
    const double eps = std::numeric_limits<double>::epsilon();
    const bool done = bisected ? step <= 4.0 * eps * std::abs(next)
                               : step <= 1e-3 * std::abs(next) && 10.0 * c * step * step * step <= eps * std::abs(next);
    x = next;
    if (done || lo == hi) break;
  }
  const Universal g = universal(beta, x);
  const double rn = r0 * g.g0 + eta0 * g.g1 + mu * g.g2;
  // The Lagrange coefficients, less one where they are near one, so that
  // a short drift adds a small change to (r, v) instead of rounding the
  // whole of f r and gd v: new (r, v) = (f r + g v, fd r + gd v).
  const double inv_rn = 1.0 / rn;
  const double f_1 = -mu * g.g2 * inv_r0;
  const double gg = r0 * g.g1 + eta0 * g.g2;
  const double fd = -mu * g.g1 * inv_r0 * inv_rn;
  const double gd_1 = -mu * g.g2 * inv_rn;
  for (int c = 0; c < 3; ++c) {
    const double rc = r[c], vc = v[c];
    r[c] += f_1 * rc + gg * vc;
    v[c] += fd * rc + gd_1 * vc;
  }
  return it + 1;
}

}  // namespace partix::detail
