// Long-run energy: |dE/E| against t over 1e4 Kepler orbits (e = 0.5) for
// the symplectic methods, sampled at log-spaced times, with Brouwer's law as
// the reference: round-off in a well-written integrator random-walks, so
// its energy error grows like eps * sqrt(steps) (Brouwer 1937; Hairer,
// McLachlan & Razakarivony 2008). Symplectic truncation error stays bounded
// and does not grow, so what grows in the plot is round-off (or a bias).
//
//   bench_energy_drift [--out energy_drift.csv] [--orbits 10000] [--steps-per-orbit 1000]
//
// yoshida4 runs at twice the steps per orbit (three evaluations each), so
// that its truncation error (~1e-12) approaches the round-off it is meant
// to show.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <numbers>
#include <string>

#include "../tests/test_util.hpp"
#include "bench_common.hpp"
#include "partix/partix_scene.hpp"

int main(int argc, char** argv) {
  std::string out = "energy_drift.csv";
  long orbits = 10000, per_orbit = 1000;
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::strcmp(argv[i], "--out") == 0)
      out = argv[++i];
    else if (std::strcmp(argv[i], "--orbits") == 0)
      orbits = std::atol(argv[++i]);
    else if (std::strcmp(argv[i], "--steps-per-orbit") == 0)
      per_orbit = std::atol(argv[++i]);
  }
  if (partix::bench::tiny()) orbits = 3;
  std::FILE* f = std::fopen(out.c_str(), "w");
  if (!f) return 4;
  std::fputs("method,steps_per_orbit,step,time,orbits,rel_energy_error,max_rel_energy_error,brouwer_reference\n", f);
  const double period = 2.0 * std::numbers::pi;
  for (const std::string m : {"leapfrog", "yoshida4"}) {
    const long spo = m == "yoshida4" ? 2 * per_orbit : per_orbit;
    auto sys = partix::build_system(partix::test::kepler_scene(m, period / static_cast<double>(spo), 0.5));
    sys->set_profiling(false);
    const double e0 = sys->diagnostics().energy();
    const long total = orbits * spo;
    // Sampled at whole orbits (the same orbital phase, pericentre), so the
    // bounded periodic part of the truncation error mostly cancels and what
    // remains is the secular part: drift and round-off.
    double next = 1.0, max_de = 0.0;
    for (long k = 1; k <= total; ++k) {
      sys->step();
      max_de = std::max(max_de, k % 64 == 0 ? std::abs(sys->diagnostics().energy() / e0 - 1.0) : 0.0);
      if (k % spo != 0 || (static_cast<double>(k / spo) < next && k != total)) continue;
      next *= 1.05;  // ~47 samples per decade of orbits
      const double de = std::abs(sys->diagnostics().energy() / e0 - 1.0);
      max_de = std::max(max_de, de);  // (also sampled every 64 steps above)
      // eps * sqrt(steps): the slope-1/2 line the round-off follows.
      std::fprintf(f, "%s,%ld,%ld,%.9g,%.9g,%.6e,%.6e,%.6e\n", m.c_str(), spo, k, sys->time(), sys->time() / period, de,
                   max_de, 2.2e-16 * std::sqrt(static_cast<double>(k)));
    }
    std::fprintf(stderr, "%s (%ld steps per orbit): %ld orbits, final |dE/E| %.3g, max %.3g\n", m.c_str(), spo, orbits,
                 std::abs(sys->diagnostics().energy() / e0 - 1.0), max_de);
  }
  std::fclose(f);
  return 0;
}
