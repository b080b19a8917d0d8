#include "partix/system/energy_guard.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "partix/plugin/keys.hpp"
#include "partix/system.hpp"

namespace partix {

EnergyGuard::EnergyGuard(const System& sys, double bound, std::optional<std::pair<double, double>> e0_and_scale)
    : bound_(bound) {
  if (e0_and_scale) {
    e0_ = e0_and_scale->first;
    scale_ = e0_and_scale->second;
  } else {
    const Diagnostics d = sys.diagnostics();
    e0_ = d.energy();
    scale_ = e0_ != 0.0 ? std::abs(e0_) : d.kinetic + std::abs(d.potential);
  }
  // A system with no energy at all: any energy is an error of 1 (not inf).
  if (!(scale_ > 0.0)) scale_ = 1.0;
  std::vector<double> e;
  split_ = sys.particle_energies(e);
  const std::uint64_t* ids = sys.store().ids();
  start_.reserve(e.size());
  for (std::size_t i = 0; i < e.size(); ++i) start_.emplace_back(ids[i], e[i]);
  std::sort(start_.begin(), start_.end());
}

std::optional<EnergyReport> EnergyGuard::check(const System& sys, const Diagnostics& d) const {
  const double err = relative_error(d.energy());
  // A NaN energy is a failed check too (the negated comparison).
  if (err <= bound_) return std::nullopt;
  EnergyReport r{.step = d.step, .time = d.time, .e0 = e0_, .e = d.energy(), .relative_error = err, .bound = bound_};
  std::vector<double> now;
  if (!split_ || !sys.particle_energies(now)) {
    r.note = "a kernel cannot split its energy among particles";
    return r;
  }
  const ParticleStore& st = sys.store();
  const std::uint64_t* ids = st.ids();
  std::vector<EnergyContributor> all;
  std::size_t unmatched = 0;
  for (std::size_t i = 0; i < now.size(); ++i) {
    const auto it = std::lower_bound(start_.begin(), start_.end(), std::pair<std::uint64_t, double>{ids[i], -INFINITY});
    if (it == start_.end() || it->first != ids[i]) {
      ++unmatched;
      continue;
    }
    const double* x = st.vec(Attr::Position);
    all.push_back({ids[i], now[i] - it->second, {x[i], x[st.stride() + i], x[2 * st.stride() + i]}});
  }
  const std::size_t top = std::min<std::size_t>(2, all.size());
  std::partial_sort(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(top), all.end(),
                    [](const EnergyContributor& a, const EnergyContributor& b) {
                      const double fa = std::abs(a.change), fb = std::abs(b.change);
                      return fa != fb ? !(fa <= fb) : a.id < b.id;  // NaN first: the likeliest culprit
                    });
  r.contributors.assign(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(top));
  if (unmatched) r.note = std::to_string(unmatched) + " particles are newer than the reference";
  return r;
}

namespace {
// Enough digits to read, not the 17 that round-trip.
std::string brief(double v, int digits = 4) {
  char b[40];
  std::snprintf(b, sizeof b, "%.*g", digits, v);
  return b;
}
}  // namespace

std::string EnergyReport::message() const {
  std::string m = "energy error " + brief(relative_error) +
                  " exceeds simulation.max_energy_error = " + format_number(bound) + " at step " +
                  std::to_string(step) + " (t = " + format_number(time) + "; E = " + brief(e, 10) +
                  ", E0 = " + brief(e0, 10) + ")";
  if (!contributors.empty()) {
    m += "; largest changes:";
    for (std::size_t k = 0; k < contributors.size(); ++k) {
      const EnergyContributor& c = contributors[k];
      m += (k ? "," : "") + std::string(" particle id ") + std::to_string(c.id) + " dE = " + brief(c.change) + " at (" +
           brief(c.position.x, 6) + ", " + brief(c.position.y, 6) + ", " + brief(c.position.z, 6) + ")";
    }
  }
  if (!note.empty()) m += " (" + note + ")";
  return m;
}

}  // namespace partix
