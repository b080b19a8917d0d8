// Error against run time. For each problem and method: fixed-step methods
// at h = T / (100 * 2^k) until the error stops falling (the round-off
// floor) or one run passes the time cap; adaptive methods at tol = 1e-3 ..
// 1e-14. Writes one CSV row per (run, error measure) with the wall time
// (min and median of repetitions totalling at least 0.2 s), derivative
// evaluations and accepted / rejected steps. With Boost headers present,
// Boost.Odeint solves the Kepler problems in the same run as a peer.
//
//   bench_work_precision [--out work_precision.csv]
//   python3 bench/plot_work_precision.py work_precision.csv work_precision.png
//
// PARTIX_BENCH_TINY=1: one coarse point per method, one repetition (the
// ctest smoke run). PARTIX_WP_ONLY=prefix: only the problems whose name
// starts so. PARTIX_WP_MIN_TIME=s: the repetition total (default 0.2).
// Other arguments (--benchmark_*) are ignored.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "bench_common.hpp"
#include "work_precision_odeint.hpp"
#include "work_precision_problems.hpp"

namespace partix::bench {
namespace {

using Clock = std::chrono::steady_clock;

struct Config {
  double min_total_s = 0.2;  // repetitions of one point total at least this
  double cap_s = 1.0;        // a fixed-step sweep stops after a run this long
  bool tiny = false;
};

struct Point {
  std::vector<double> errors;
  StepCounters counters{};
  double wall_min = 0.0, wall_median = 0.0;
  int reps = 0;
};

bool adaptive(const std::string& m) { return is_adaptive_integrator(m); }

// "wh-c11": wh with the corrector of order 11.
std::string integrator_of(const std::string& method) { return method.rfind("wh-c", 0) == 0 ? "wh" : method; }

std::unique_ptr<System> make(const Problem& p, const std::string& method, double param) {
  SceneDesc s = p.scene();
  s.system.integrator = integrator_of(method);
  if (method.rfind("wh-c", 0) == 0) s.system.integrator_options.wh.corrector = std::stoi(method.substr(4));
  s.system.dt = adaptive(method) ? p.T / 100 : param;
  s.system.integrator_options.adaptive.rtol = param;
  s.system.integrator_options.adaptive.atol = param * p.length;
  s.system.integrator_options.ias15.epsilon = param;  // ias15's own accuracy knob, swept like rtol
  auto sys = build_system(s);
  p.add_kernels(*sys);
  sys->set_profiling(false);  // as a host that does not read the profile
  return sys;
}

// Advances to T: n equal steps, or adaptive steps with the last one clamped.
// When e0 is given, tracks max |E/E0 - 1| after every step.
double advance(System& sys, const Problem& p, const std::string& method, double param, const double* e0) {
  double max_de = 0.0;
  auto observe = [&] {
    if (e0) max_de = std::max(max_de, std::abs(sys.diagnostics().energy() / *e0 - 1.0));
  };
  if (adaptive(method)) {
    while (p.T - sys.time() > 1e-14 * p.T) {
      sys.set_dt(std::min(sys.dt(), p.T - sys.time()));
      sys.step();
      observe();
    }
  } else {
    const auto n = static_cast<std::int64_t>(std::llround(p.T / param));
    for (std::int64_t k = 0; k < n; ++k) {
      sys.step();
      observe();
    }
  }
  return max_de;
}

Point measure(const Problem& p, const std::string& method, double param, const Config& cfg) {
  Point out;
  {
    // Untimed run for the error measures (energy tracking costs time).
    auto sys = make(p, method, param);
    const double e0 = sys->diagnostics().energy();
    const double max_de = advance(*sys, p, method, param, p.track_energy ? &e0 : nullptr);
    out.errors = p.errors(*sys, max_de);
    out.counters = sys->counters();
  }
  std::vector<double> times;
  double total = 0.0;
  do {
    auto sys = make(p, method, param);
    const auto t0 = Clock::now();
    advance(*sys, p, method, param, nullptr);
    const double dt = std::chrono::duration<double>(Clock::now() - t0).count();
    times.push_back(dt);
    total += dt;
  } while (!cfg.tiny && (total < cfg.min_total_s || times.size() < 3) && times.front() < cfg.cap_s);
  std::sort(times.begin(), times.end());
  out.wall_min = times.front();
  out.wall_median = times[times.size() / 2];
  out.reps = static_cast<int>(times.size());
  return out;
}

void write_rows(std::FILE* f, const Problem& p, const std::string& method, const char* kind, double param,
                const Point& pt, const char* peer) {
  for (std::size_t k = 0; k < p.measures.size(); ++k)
    std::fprintf(f, "%s,%s,%s,%.17g,%s,%.6e,%.6e,%.6e,%d,%lld,%lld,%lld,%s\n", p.name.c_str(), method.c_str(), kind,
                 param, p.measures[k].c_str(), pt.errors[k], pt.wall_min, pt.wall_median, pt.reps,
                 static_cast<long long>(pt.counters.evaluations), static_cast<long long>(pt.counters.accepted),
                 static_cast<long long>(pt.counters.rejected), peer);
  std::fflush(f);
}

void sweep_fixed(std::FILE* f, const Problem& p, const std::string& method, const Config& cfg) {
  double prev = INFINITY;
  for (int k = 0; k <= 20; ++k) {
    const double h = p.T / (100.0 * std::ldexp(1.0, k));
    Point pt;
    try {
      pt = measure(p, method, h, cfg);
    } catch (const std::exception& e) {  // non-finite (unstable at this h) or solver failure
      std::fprintf(stderr, "  %s %s h=%.3g: %s\n", p.name.c_str(), method.c_str(), h, e.what());
      if (cfg.tiny) return;
      continue;
    }
    write_rows(f, p, method, "dt", h, pt, "partix");
    const double err = pt.errors.front();
    // The round-off floor: the error is small and halving h no longer
    // reduces it much (large errors that stall are pre-asymptotic, not a
    // floor: keep halving until the time cap).
    if (cfg.tiny || err < 1e-15 || (err < 1e-6 && err > 0.7 * prev) || pt.wall_min > cfg.cap_s) return;
    prev = err;
  }
}

void sweep_adaptive(std::FILE* f, const Problem& p, const std::string& method, const Config& cfg) {
  // ias15's epsilon stops at its rounding floor, 1e-12 (see Ias15Desc).
  const int last = method == "ias15" ? 12 : 14;
  for (int k = 3; k <= last; ++k) {
    const double tol = std::pow(10.0, -k);
    try {
      write_rows(f, p, method, "tol", tol, measure(p, method, tol, cfg), "partix");
    } catch (const std::exception& e) {
      std::fprintf(stderr, "  %s %s tol=%.0e: %s\n", p.name.c_str(), method.c_str(), tol, e.what());
    }
    if (cfg.tiny) return;
  }
}

}  // namespace
}  // namespace partix::bench

int main(int argc, char** argv) {
  using namespace partix::bench;
  std::string out = "work_precision.csv";
  for (int i = 1; i < argc; ++i)
    if (std::strcmp(argv[i], "--out") == 0 && i + 1 < argc) out = argv[++i];
  Config cfg;
  cfg.tiny = tiny();
  if (const char* m = std::getenv("PARTIX_WP_MIN_TIME")) cfg.min_total_s = std::atof(m);
  std::FILE* f = std::fopen(out.c_str(), "w");
  if (!f) {
    std::fprintf(stderr, "%s: cannot open for writing\n", out.c_str());
    return 4;
  }
  std::fputs(
      "problem,method,param_kind,param,measure,error,wall_min_s,wall_median_s,repetitions,evaluations,"
      "accepted,rejected,peer\n",
      f);
  const std::vector<std::string> fixed = {"euler", "semi-implicit-euler", "midpoint", "rk4", "leapfrog", "yoshida4",
                                          "sb3a",  "blanes-moan6"};
  const std::vector<std::string> adaptive_methods = {"bs32", "dopri5", "doubling", "ias15"};
  std::vector<Problem> problems = {oscillator_problem(),        kepler_problem(0.5, 1),  kepler_problem(0.5, 10),
                                   kepler_problem(0.9, 1),      kepler_problem(0.9, 10), kepler_problem(0.99, 10),
                                   arenstorf_problem(),         stiff_chain_problem(),   plummer_problem(),
                                   outer_solar_system_problem()};
  // The Solar System and the most eccentric orbit: the methods a
  // planetary dynamicist compares (REBOUND's are measured beside them);
  // the other Kepler problems: every method, wh among them.
  auto planetary = [](const Problem& p) {
    return p.name == "outer_solar_system" || p.name.rfind("kepler_e0.99", 0) == 0;
  };
  const std::vector<std::string> planetary_fixed = {"leapfrog", "yoshida4", "sb3a", "blanes-moan6", "wh", "wh-c11"};
  const std::vector<std::string> planetary_adaptive = {"dopri5", "ias15"};
  const char* only = std::getenv("PARTIX_WP_ONLY");  // a problem-name prefix, to rerun one problem
  for (const Problem& p : problems) {
    if (only && p.name.rfind(only, 0) != 0) continue;
    std::fprintf(stderr, "%s\n", p.name.c_str());
    const bool planet = planetary(p);
    for (const auto& m : planet ? planetary_fixed : fixed) sweep_fixed(f, p, m, cfg);
    if (!planet && p.name.rfind("kepler", 0) == 0)
      for (const char* m : {"wh", "wh-c11"}) sweep_fixed(f, p, m, cfg);
    // Backward Euler where its Jacobians exist (not the bench-local kernel).
    if (p.name == "oscillator" || p.name == "stiff_chain") sweep_fixed(f, p, "backward-euler", cfg);
    for (const auto& m : planet ? planetary_adaptive : adaptive_methods) sweep_adaptive(f, p, m, cfg);
    if (p.name.rfind("kepler", 0) == 0) odeint_peer(f, p, cfg.tiny, cfg.min_total_s);
  }
  std::fclose(f);
  std::fprintf(stderr, "wrote %s\n", out.c_str());
  return 0;
}
