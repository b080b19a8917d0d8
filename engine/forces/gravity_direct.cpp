#include <cmath>
#include <cstdio>
#include <span>

#include "gravity_sums.hpp"
#include "partix/core/parallel.hpp"
#include "partix/forces/gravity.hpp"

namespace partix {
namespace {

// Each target is one task's work against every source; 16 targets per task
// at N >= 1e3 is already ~16e3 interactions (>10 us), enough for TBB.
constexpr std::size_t kDirectGrain = 16;

struct Sources {
  const double* x;
  const double* y;
  const double* z;
  const double* m;  // nullptr: uniform mass
  std::size_t n;
};

// Writes G-scaled accelerations (added to a) and/or potentials per unit
// mass (phi) for every particle of the state, or for the listed targets.
void direct(const ForceState& st, const GravityDesc& d, double* a, double* phi,
            std::span<const std::uint32_t> targets = {}, bool all = true) {
  const std::size_t n = st.n(), stride = st.stride();
  const bool masses = st.store.has(Attr::Mass);
  const Sources src{st.x, st.x + stride, st.x + 2 * stride, masses ? st.store.scalar(Attr::Mass) : nullptr, n};
  const double scale = d.G * (masses ? 1.0 : st.store.uniform_mass());
  const double eps2 = d.softening * d.softening;
  parallel_for(all ? n : targets.size(), kDirectGrain, [&](std::size_t b, std::size_t e) {
    for (std::size_t k = b; k < e; ++k) {
      const std::size_t i = all ? k : targets[k];
      const detail::GravitySum g =
          detail::sum_points(src.x, src.y, src.z, src.m, n, src.x[i], src.y[i], src.z[i], eps2);
      const double p = g.phi;
      if (a)
        for (int c = 0; c < 3; ++c) a[c * stride + i] += scale * g.a[c];
      // The self term (r = eps) is a constant offset of softened
      // potentials; it is removed so that phi is the pair sum.
      if (phi) phi[i] = -scale * (p - (eps2 > 0.0 ? (masses ? src.m[i] : 1.0) / std::sqrt(eps2) : 0.0));
    }
  });
}

}  // namespace

void DirectGravity::accumulate(const ForceState& s, double* a) const { direct(s, d_, a, nullptr); }

void DirectGravity::accumulate_subset(const ForceState& s, double* a, std::span<const std::uint32_t> targets) const {
  direct(s, d_, a, nullptr, targets, false);
}

void DirectGravity::potentials(const ForceState& s, double* phi) const { direct(s, d_, nullptr, phi); }

bool DirectGravity::particle_energies(const ForceState& s, double* e) const {
  std::vector<double> phi(s.n());
  potentials(s, phi.data());
  for (std::size_t i = 0; i < s.n(); ++i) e[i] += 0.5 * s.mass(i) * phi[i];
  return true;
}

double DirectGravity::potential(const ForceState& s) const {
  std::vector<double> phi(s.n());
  potentials(s, phi.data());
  return 0.5 * deterministic_sum(s.n(), [&](std::size_t i) { return s.mass(i) * phi[i]; });
}

std::string gravity_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

std::string gravity_precision() {
#if defined(__AVX512F__)
  return "double precision (AVX-512: rsqrt14 + two Newton steps)";
#elif defined(__AVX2__) && defined(__FMA__)
  return "double precision (AVX2: sqrt and division)";
#else
  return "double precision (scalar sqrt)";
#endif
}

std::string DirectGravity::describe() const {
  return "gravity_direct: softened direct summation, G = " + gravity_number(d_.G) +
         ", eps = " + gravity_number(d_.softening) + ", " + gravity_precision();
}

}  // namespace partix
