// `partix scale`: a scene at several thread counts, timed per phase and
// kernel (the profile of `partix run --profile`), as a table, scaling.csv
// and scaling.png. Strong scaling keeps the scene; --weak grows every
// generator's count with the thread count.
#include <oneapi/tbb/global_control.h>
#include <oneapi/tbb/info.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>

#include "../load/document.hpp"
#include "commands.hpp"
#include "partix/io/line_chart.hpp"
#include "partix/partix_scene.hpp"

namespace partix::cli {
namespace {

struct Part {
  std::string name;
  double seconds = 0.0;  ///< per step
};

struct Measured {
  int threads = 0;
  std::size_t n = 0;
  std::vector<Part> parts;  ///< "step" first, then phases and kernels in the profile's order
  std::uint64_t hash = 0;   ///< of the final positions and velocities
};

// Weak scaling: every generator's integer `count` times threads / first.
toml::table grown(const toml::table& doc, int threads, int first, const std::string& path) {
  toml::table out = doc;
  int changed = 0;
  if (toml::array* gens = out["generators"].as_array())
    for (toml::node& g : *gens)
      if (toml::table* t = g.as_table())
        if (auto* count = t->get_as<std::int64_t>("count")) {
          **count = **count * threads / first;
          ++changed;
        }
  if (changed == 0)
    throw SceneError(path +
                     ": --weak grows the generators' counts with the threads, and no [[generators]] table "
                     "has a count");
  return out;
}

std::uint64_t state_hash(const ParticleStore& s) {
  std::uint64_t h = 1469598103934665603ull;
  for (Attr a : {Attr::Position, Attr::Velocity})
    for (int c = 0; c < 3; ++c)
      for (std::size_t i = 0; i < s.size(); ++i) {
        std::uint64_t bits = 0;
        std::memcpy(&bits, s.component(a, c) + i, sizeof bits);
        h = (h ^ bits) * 1099511628211ull;
      }
  return h;
}

Measured measure(const toml::table& doc, const ScaleOptions& o, int threads) {
  SceneDesc scene = detail::read_scene_document(doc, o.scene);
  scene.system.threads = threads;
  std::unique_ptr<System> sys = build_system(scene);
  check_start(o.scene, scene, *sys);
  sys->set_profiling(true);
  for (std::int64_t k = 0; k < o.warmup; ++k) sys->step();
  std::map<std::string, double> before;
  for (const auto& e : sys->profile().entries()) before[e.name] = e.total_s;
  const auto t0 = std::chrono::steady_clock::now();
  for (std::int64_t k = 0; k < o.steps; ++k) sys->step();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  Measured m{threads, sys->store().size(), {{"step", wall / static_cast<double>(o.steps)}}, state_hash(sys->store())};
  for (const auto& e : sys->profile().entries()) {
    if (e.name == "step") continue;  // the system's own timer of the whole step: the wall time above
    const double s = e.total_s - (before.count(e.name) ? before[e.name] : 0.0);
    if (s > 0.0) m.parts.push_back({e.name, s / static_cast<double>(o.steps)});
  }
  return m;
}

const Part* find(const Measured& m, const std::string& name) {
  for (const Part& p : m.parts)
    if (p.name == name) return &p;
  return nullptr;
}

}  // namespace

int scale(const ScaleOptions& o) {
  std::vector<Measured> runs;
  const int cores = oneapi::tbb::info::default_concurrency();
  const int most = *std::max_element(o.threads.begin(), o.threads.end());
  // Counts above the cores are allowed here (marked oversubscribed).
  oneapi::tbb::global_control limit(oneapi::tbb::global_control::max_allowed_parallelism,
                                    static_cast<std::size_t>(most));
  std::string name, dir;
  try {
    const toml::table doc = detail::scene_document(o.scene, o.sets);
    name = detail::read_scene_document(doc, o.scene).name;
    dir = o.out.empty() ? "out/" + name + "-scaling" : o.out;
    // The folder before the measuring, so that a bad one costs no run.
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec || !std::filesystem::is_directory(dir)) {
      std::fprintf(stderr, "error: %s: cannot create the output folder (%s)\n", dir.c_str(),
                   ec ? ec.message().c_str() : "not a directory");
      return kExitOutput;
    }
    for (int t : o.threads) {
      if (!o.quiet) std::fprintf(stderr, "partix scale: %d thread%s ...\n", t, t == 1 ? "" : "s");
      runs.push_back(measure(o.weak ? grown(doc, t, o.threads.front(), o.scene) : doc, o, t));
    }
  } catch (const SceneError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return kExitScene;
  } catch (const NonFiniteError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return kExitNonFinite;
  } catch (const SolverError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return kExitNonFinite;
  }

  // Speed-up against the first count's time for the same part. Weak
  // scaling grows the work by w = N(T) / N(first) (the measured counts:
  // integer counts round), so its scaled speed-up is w t(first) / t(T).
  const Measured& base = runs.front();
  std::string csv = "threads,n,part,seconds_per_step,speedup,efficiency,serial_fraction,oversubscribed\n";
  std::printf("%-8s %-10s %-24s %14s %9s %11s %8s\n", "threads", "N", "part", "s/step", "speed-up", "efficiency",
              "serial");
  std::vector<std::string> names;
  for (const Part& p : base.parts) names.push_back(p.name);
  std::map<std::string, std::vector<std::pair<double, double>>> speedups, efficiencies;
  int small = 0;  // rows under 0.1% of a step: in the file, not the table
  for (const Measured& m : runs) {
    const double ideal = static_cast<double>(m.threads) / static_cast<double>(base.threads);
    const double grown = static_cast<double>(m.n) / static_cast<double>(base.n);
    for (const Part& p : m.parts) {
      const Part* b = find(base, p.name);
      const double ratio = b ? b->seconds / p.seconds : std::numeric_limits<double>::quiet_NaN();
      const double speedup = o.weak ? ratio * grown : ratio;
      const double efficiency = speedup / ideal;
      // The serial fraction that explains the speed-up: Amdahl's law
      // (strong) or Gustafson's (weak); none at the first count.
      const double serial = ideal <= 1.0 ? std::numeric_limits<double>::quiet_NaN()
                            : o.weak     ? (ideal - speedup) / (ideal - 1.0)
                                         : (1.0 / speedup - 1.0 / ideal) / (1.0 - 1.0 / ideal);
      char row[512];
      std::snprintf(row, sizeof row, "%d,%zu,%s,%.9g,%.6g,%.6g,%.4g,%d\n", m.threads, m.n, p.name.c_str(), p.seconds,
                    speedup, efficiency, serial, m.threads > cores ? 1 : 0);
      csv += row;
      if (b) {
        speedups[p.name].emplace_back(m.threads, speedup);
        efficiencies[p.name].emplace_back(m.threads, efficiency);
      }
      if (p.seconds < 1e-3 * m.parts.front().seconds) {
        ++small;
        continue;
      }
      std::printf("%-8s %-10zu %-24s %14.6g %9.3f %11.3f %8.3f\n",
                  (std::to_string(m.threads) + (m.threads > cores ? "*" : "")).c_str(), m.n, p.name.c_str(), p.seconds,
                  speedup, efficiency, serial);
    }
  }
  if (small > 0) std::printf("(%d rows under 0.1%% of a step left out here; all are in scaling.csv)\n", small);
  if (most > cores) std::printf("* more threads than the %d cores here: oversubscribed\n", cores);
  if (!o.weak) {
    bool same = true;
    for (const Measured& m : runs) same = same && m.hash == base.hash;
    std::printf("final state: %s on every thread count\n", same ? "the same bits" : "DIFFERENT bits");
  }

  // The chart: the step and its largest parts (those over 2% of a step).
  std::vector<std::string> shown;
  for (const std::string& n : names) {
    const Part* b = find(base, n);
    if (n == "step" || (b && b->seconds > 0.02 * base.parts.front().seconds)) shown.push_back(n);
    if (shown.size() == 8) break;
  }
  const std::string x_label = most > cores ? "threads (over " + std::to_string(cores) + ": oversubscribed)" : "threads";
  ChartPanel sp{o.weak ? "scaled speed-up (weak), N = " + std::to_string(base.n) + " at " +
                             std::to_string(base.threads) + " grown with the threads"
                       : "speed-up (strong), N = " + std::to_string(base.n),
                x_label,
                "speed-up",
                {},
                0.0,
                0.0};
  ChartPanel ef{"parallel efficiency", x_label, "efficiency", {}, 0.0, 1.0};
  ChartSeries ideal_s{"ideal", {}, {}, {0, 0, 0}, true}, ideal_e = ideal_s;
  for (const Measured& m : runs) {
    sp.x_ticks.push_back(m.threads);
    ef.x_ticks.push_back(m.threads);
    ideal_s.x.push_back(m.threads);
    ideal_s.y.push_back(static_cast<double>(m.threads) / base.threads);
    ideal_e.x.push_back(m.threads);
    ideal_e.y.push_back(1.0);
  }
  sp.series.push_back(ideal_s);
  ef.series.push_back(ideal_e);
  for (std::size_t k = 0; k < shown.size(); ++k) {
    ChartSeries s{shown[k], {}, {}, chart_color(k), false}, e = s;
    for (const auto& [t, v] : speedups[shown[k]]) {
      s.x.push_back(t);
      s.y.push_back(v);
    }
    for (const auto& [t, v] : efficiencies[shown[k]]) {
      e.x.push_back(t);
      e.y.push_back(v);
    }
    sp.series.push_back(s);
    ef.series.push_back(e);
  }
  try {
    write_file_whole(dir + "/scaling.csv", csv);
    write_png(line_chart({sp, ef}, 1400, 560), dir + "/scaling.png");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return kExitOutput;
  }
  if (!o.quiet)
    std::fprintf(stderr, "partix scale: wrote %s/scaling.csv and %s/scaling.png\n", dir.c_str(), dir.c_str());
  return 0;
}

}  // namespace partix::cli
