#include "partix/system/stability.hpp"

#include <cmath>
#include <cstdint>

#include "partix/core/aligned_buffer.hpp"
#include "partix/integrate/stability.hpp"
#include "partix/plugin/keys.hpp"
#include "partix/plugin/registry.hpp"
#include "partix/system.hpp"

namespace partix {
namespace {

// The largest |eigenvalue| of da/dx at the current state, by power
// iteration on the system's Jacobian products (pinned rows filtered, so
// they drop out). Converges on the Rayleigh quotient as (lambda2 /
// lambda1)^k; the iteration stops once the estimate is steady to 1e-7.
double largest_jacobian_eigenvalue(System& sys) {
  const ParticleStore& st = sys.store();
  const std::size_t len = st.vec_len(), n = st.size(), stride = st.stride();
  if (n == 0) return 0.0;
  AlignedBuffer ub(len * sizeof(double)), wb(len * sizeof(double)), zb(len * sizeof(double));
  auto* u = reinterpret_cast<double*>(ub.data());
  auto* w = reinterpret_cast<double*>(wb.data());
  const auto* zero = reinterpret_cast<const double*>(zb.data());
  // A fixed pseudo-random start (every mode present, the same bits each run).
  std::uint64_t r = 0x9E3779B97F4A7C15ull;
  for (int c = 0; c < 3; ++c)
    for (std::size_t i = 0; i < n; ++i) {
      r = r * 6364136223846793005ull + 1442695040888963407ull;
      u[c * stride + i] = static_cast<double>(r >> 11) * 0x1.0p-53 - 0.5;
    }
  sys.filter_constrained(u);
  auto norm = [&](const double* a) {
    double s = 0.0;
    for (std::size_t i = 0; i < len; ++i) s += a[i] * a[i];
    return std::sqrt(s);
  };
  double un = norm(u), lambda = 0.0;
  if (!(un > 0.0)) return 0.0;
  const double* x = st.vec(Attr::Position);
  const double* v = st.vec(Attr::Velocity);
  for (int k = 0; k < 200; ++k) {
    for (std::size_t i = 0; i < len; ++i) u[i] /= un;
    sys.jacobian_product(x, v, sys.time(), u, zero, w);
    const double next = norm(w);
    if (!(next > 0.0) || !std::isfinite(next)) return std::isfinite(next) ? 0.0 : next;
    const bool steady = k > 10 && std::abs(next - lambda) <= 1e-7 * next;
    lambda = next;
    std::swap(u, w);
    un = next;
    if (steady) break;
  }
  return lambda;
}

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.5g", v);
  return b;
}

}  // namespace

StabilityAdvice advise_stability(System& sys) {
  StabilityAdvice a;
  a.integrator = sys.desc().integrator;
  const IntegratorPlugin* p = registry().integrators.find(a.integrator);
  a.adaptive = p && p->family == IntegratorFamily::Adaptive;
  a.method_limit = oscillator_stability_limit(a.integrator, sys.desc().integrator_options);
  std::string jacobian_kernels;
  for (const auto& k : sys.kernels())
    if (k->has_jacobian()) jacobian_kernels += (jacobian_kernels.empty() ? "" : ", ") + std::string(k->name());
  if (!jacobian_kernels.empty()) {
    a.omega = std::sqrt(largest_jacobian_eigenvalue(sys));
    a.source = jacobian_kernels + " (power iteration on the Jacobian at the current state)";
  }
  for (FrequencyHint& h : sys.frequency_hints()) {
    if (!h.bounds_stability)
      a.unresolved.push_back(std::move(h));
    else if (h.omega > a.omega) {
      a.omega = h.omega;
      a.source = std::move(h.what);
    }
  }
  if (a.omega > 0.0 && std::isfinite(a.omega)) a.dt_limit = a.method_limit / a.omega;
  if (a.method_limit == 0.0 && a.omega > 0.0) a.dt_limit = 0.0;
  return a;
}

std::vector<std::string> StabilityAdvice::describe(double dt) const {
  std::vector<std::string> out;
  if (omega > 0.0)
    out.push_back("stiffest mode w = " + fmt(omega) + " rad/time, from " + source);
  else
    out.push_back("no mode bounds the step (no kernel with a Jacobian or a stiffness)");
  const std::string lim = "dt w < " + fmt(method_limit);
  if (std::isinf(method_limit)) {
    out.push_back(integrator + " is stable at any dt on oscillations (it damps the fast modes)");
  } else if (method_limit == 0.0) {
    out.push_back(integrator +
                  " gains energy on an undamped oscillation at any dt (use leapfrog, yoshida4 or an implicit "
                  "method for long runs)");
  } else if (omega > 0.0) {
    if (adaptive) {
      out.push_back(integrator + " chooses its own step; this mode caps it near dt = " + fmt(dt_limit) + " (" + lim +
                    "), so a stiff scene runs slowly (backward-euler is not capped)");
    } else {
      std::string line = integrator + " is stable for dt < " + fmt(dt_limit) + " (" + lim + "); dt = " + fmt(dt);
      if (dt > dt_limit)
        line += " is " + fmt(dt / dt_limit) + " times that: the run will blow up (reduce dt, or use backward-euler)";
      else
        line += " is " + fmt(dt / dt_limit) + " of it";
      out.push_back(line);
    }
  }
  const double resolve = std::isfinite(method_limit) && method_limit > 0.0 ? method_limit : 2.0;
  for (const FrequencyHint& h : unresolved) {
    if (std::isinf(h.omega)) {
      out.push_back("unresolved: " + h.what);
    } else {
      const bool resolved = adaptive || h.omega * dt <= resolve;
      out.push_back(std::string(resolved ? "resolved" : "unresolved") + ": " + h.what + " move at w = " + fmt(h.omega) +
                    ", dt w = " + fmt(h.omega * dt) +
                    (resolved ? "" : " (resolved below dt = " + fmt(resolve / h.omega) + ")"));
    }
  }
  return out;
}

}  // namespace partix
