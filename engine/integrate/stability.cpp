#include "partix/integrate/stability.hpp"

#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "partix/core/aligned_buffer.hpp"
#include "partix/integrate/integrator.hpp"
#include "partix/plugin/registry.hpp"

namespace partix {
namespace {

// The unit oscillator in every slot of one store-shaped block (stride 8):
// a = -x, with the Jacobian and unit masses that implicit methods ask for.
class UnitOscillator final : public Derivatives {
 public:
  void accelerations(const double* x, const double* /*v*/, double /*t*/, double* a) override {
    for (std::size_t i = 0; i < kLen; ++i) a[i] = -x[i];
  }
  void jacobian_product(const double*, const double*, double, const double* ux, const double* /*uv*/,
                        double* out) override {
    for (std::size_t i = 0; i < kLen; ++i) out[i] = -ux[i];
  }
  std::string_view missing_jacobian() const override { return {}; }
  void masses(double* m) const override {
    for (std::size_t i = 0; i < kLen; ++i) m[i] = 1.0;
  }
  static constexpr std::size_t kLen = 24;
};

// Spectral radius of the method's one-step map at h (w = 1): the map is
// linear, so its columns are the steps from (1, 0) and (0, 1).
double amplification(const IntegratorPlugin& p, const IntegratorOptions& o, double h) {
  IntegratorOptions pinned = o;
  // Block steps: each particle takes leapfrog steps of dt / 2^b <= dt, so
  // the longest, dt, is the one to bound. Without a length the method is
  // exactly that map; with one its bins would depend on the state and the
  // two columns below would not describe one linear map.
  pinned.block.length = 0.0;
  if (p.family == IntegratorFamily::Adaptive) {
    // Every step accepted at exactly h: the tolerance can never bind.
    pinned.adaptive.rtol = 0.5;
    pinned.adaptive.atol = 1e300;
    pinned.ias15.epsilon = 1e300;
    pinned.adaptive.dt_max = h;
  }
  constexpr std::size_t n = UnitOscillator::kLen;
  std::array<double, 4> m{};
  for (int col = 0; col < 2; ++col) {
    const auto method = p.make(pinned);
    AlignedBuffer xb(n * sizeof(double)), vb(n * sizeof(double)), ab(n * sizeof(double));
    auto* x = reinterpret_cast<double*>(xb.data());
    auto* v = reinterpret_cast<double*>(vb.data());
    auto* a = reinterpret_cast<double*>(ab.data());
    for (std::size_t i = 0; i < n; ++i) {
      x[i] = col == 0 ? 1.0 : 0.0;
      v[i] = col == 0 ? 0.0 : 1.0;
    }
    UnitOscillator d;
    PhaseSpace s{x, v, x, v, a, n};
    method->step(s, false, d, 0.0, h);
    m[static_cast<std::size_t>(col)] = x[0];
    m[static_cast<std::size_t>(2 + col)] = v[0];
  }
  // Eigenvalues of [[m0, m1], [m2, m3]].
  const double tr = m[0] + m[3], det = m[0] * m[3] - m[1] * m[2];
  const double disc = 0.25 * tr * tr - det;
  if (disc < 0.0) return std::sqrt(det);
  const double r = std::sqrt(disc);
  return std::max(std::abs(0.5 * tr + r), std::abs(0.5 * tr - r));
}

}  // namespace

double oscillator_stability_limit(std::string_view integrator, const IntegratorOptions& options) {
  const IntegratorPlugin* p = registry().integrators.find(integrator);
  if (!p) throw std::invalid_argument("unknown integrator '" + std::string(integrator) + "'");
  // Stable means no growth beyond round-off: the symplectic maps have
  // |lambda| = 1 to a few ulps, the midpoint method 1 + (hw)^4/8.
  auto stable = [&](double h) { return amplification(*p, options, h) <= 1.0 + 1e-13; };
  constexpr double kFirst = 0.01, kLast = 1e3;
  if (!stable(kFirst)) return 0.0;
  double lo = kFirst, hi = kFirst;
  while (stable(hi)) {
    lo = hi;
    hi *= 1.05;
    if (hi > kLast) return std::numeric_limits<double>::infinity();
  }
  for (int k = 0; k < 60 && hi - lo > 1e-9 * hi; ++k) {
    const double mid = 0.5 * (lo + hi);
    (stable(mid) ? lo : hi) = mid;
  }
  return lo;
}

}  // namespace partix
