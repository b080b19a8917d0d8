// The head-on collision of the granular contact law in its own units, and
// the damping that gives a requested coefficient of restitution. Both laws
// are scale free in these units (x = delta / (v T), s = t / T), so one
// integration per (law, e) serves every pair of particles and every impact
// speed: x'' = -(x^p + c x^q x'), Hooke p = 1, q = 0; Hertz p = 3/2, q = 1/4.
#include <cmath>
#include <map>
#include <mutex>
#include <stdexcept>
#include <tuple>

#include "partix/forces/granular.hpp"

namespace partix {
namespace {

struct Law {
  double p, q, c;
  bool clamp;
  double force(double x, double u) const {
    // In contact from x = 0 on: the linear dashpot already acts there.
    const double xp = x > 0.0 ? std::pow(x, p) : 0.0;
    const double xq = q == 0.0 ? 1.0 : x > 0.0 ? std::pow(x, q) : 0.0;
    const double f = xp + c * xq * u;
    return clamp ? std::max(0.0, f) : f;
  }
};

struct State {
  double x, u;
};

State rk4(const Law& law, State s, double h) {
  auto acc = [&](const State& z) { return -law.force(z.x, z.u); };
  const double k1x = s.u, k1u = acc(s);
  const State s2{s.x + 0.5 * h * k1x, s.u + 0.5 * h * k1u};
  const double k2x = s2.u, k2u = acc(s2);
  const State s3{s.x + 0.5 * h * k2x, s.u + 0.5 * h * k2u};
  const double k3x = s3.u, k3u = acc(s3);
  const State s4{s.x + h * k3x, s.u + h * k3u};
  const double k4x = s4.u, k4u = acc(s4);
  return {s.x + h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x), s.u + h / 6.0 * (k1u + 2.0 * k2u + 2.0 * k3u + k4u)};
}

// The contact ends when the overlap is gone or, for the clamped law, when
// the force vanishes while the spheres separate (they then fly apart
// freely at that speed).
bool ended(const Law& law, const State& s) {
  if (s.x <= 0.0) return true;
  return law.clamp && s.u < 0.0 && std::pow(s.x, law.p) + law.c * std::pow(s.x, law.q) * s.u <= 0.0;
}

GranularRebound integrate(const Law& law) {
  // Steps small against the contact's time scale (about pi, or c for an
  // overdamped contact); the step that ends the contact is taken again in
  // ever smaller pieces, placing the end to round-off.
  // The stiff mode of an over-damped contact decays at rate c: RK4 needs h c well below 2.8.
  double h = std::min(1e-3 * std::max(1.0, law.c), 0.1 / std::max(1.0, law.c));
  State s{0.0, 1.0};
  double t = 0.0, peak = 0.0;
  bool started = false;
  for (long k = 0; k < 20000000L; ++k) {
    const State next = rk4(law, s, h);
    if (started && ended(law, next)) {
      if (h < 1e-12) {
        double frac = 1.0;
        if (law.clamp && next.x > 0.0) {
          const double f0 = std::pow(s.x, law.p) + law.c * std::pow(s.x, law.q) * s.u;
          const double f1 = std::pow(next.x, law.p) + law.c * std::pow(next.x, law.q) * next.u;
          frac = f0 / (f0 - f1);
        } else if (s.x != next.x) {
          frac = s.x / (s.x - next.x);
        }
        return {-(s.u + frac * (next.u - s.u)), t + frac * h, peak};
      }
      h /= 16.0;
      continue;
    }
    // Over-damped and free to pull: the spheres creep apart for ever and
    // never leave each other (restitution 0).
    if (s.u < 0.0 && (next.u >= 0.0 || next.u > -1e-9)) return {0.0, t, peak};
    started = true;
    s = next;
    t += h;
    peak = std::max(peak, s.x);
  }
  return {0.0, t, peak};
}

Law law_of(GranularModel m, double c, bool clamp) {
  return m == GranularModel::Hooke ? Law{1.0, 0.0, c, clamp} : Law{1.5, 0.25, c, clamp};
}

}  // namespace

GranularRebound granular_rebound(GranularModel model, double c, bool limit_damping) {
  if (!(c >= 0.0)) throw std::invalid_argument("granular_rebound: damping must be >= 0");
  return integrate(law_of(model, c, limit_damping));
}

double granular_damping_for_restitution(GranularModel model, double e, bool limit_damping) {
  if (!(e >= 0.01 && e <= 1.0))
    throw std::invalid_argument("granular: restitution must be in [0.01, 1] (below, give the damping directly)");
  if (e == 1.0) return 0.0;
  static std::mutex mutex;
  static std::map<std::tuple<int, double, bool>, double> cache;
  const auto key = std::make_tuple(static_cast<int>(model), e, limit_damping);
  {
    std::lock_guard<std::mutex> lock(mutex);
    if (auto it = cache.find(key); it != cache.end()) return it->second;
  }
  // e(c) falls monotonically from 1 at c = 0: bracket, then bisect.
  double lo = 0.0, hi = 0.5;
  while (granular_rebound(model, hi, limit_damping).restitution > e && hi < 1e3) {
    lo = hi;
    hi *= 2.0;
  }
  for (int k = 0; k < 60 && hi - lo > 1e-10 * hi; ++k) {
    const double mid = 0.5 * (lo + hi);
    (granular_rebound(model, mid, limit_damping).restitution > e ? lo : hi) = mid;
  }
  const double c = 0.5 * (lo + hi);
  std::lock_guard<std::mutex> lock(mutex);
  cache[key] = c;
  return c;
}

}  // namespace partix
