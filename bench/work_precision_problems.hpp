#pragma once
// The problems of the work-precision study: scene, end time, analytic (or
// exact modal) answer and error measures. Shared by bench_work_precision
// and the odeint peer in it.
#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>
#include <string>
#include <vector>

#include "../tests/integrator_scenes.hpp"
#include "../tests/test_util.hpp"
#include "bench_common.hpp"
#include "partix/partix_scene.hpp"
#include "partix/scene/loader.hpp"

namespace partix::bench {

// The restricted three-body problem in the rotating frame (Arenstorf
// 1963; Hairer, Norsett & Wanner I, II.0): centrifugal and Coriolis terms
// plus the two primaries' attraction. A bench-local kernel: a host adds
// kernels of its own the same way.
class ArenstorfField final : public ForceKernel {
 public:
  static constexpr double kMu = 0.012277471;
  std::string_view name() const override { return "arenstorf"; }
  void accumulate(const ForceState& s, double* a) const override {
    const std::size_t st = s.stride();
    const double mu = kMu, mu1 = 1.0 - kMu;
    for (std::size_t i = 0; i < s.n(); ++i) {
      const double x = s.x[i], y = s.x[st + i], vx = s.v[i], vy = s.v[st + i];
      const double d1 = std::pow((x + mu) * (x + mu) + y * y, 1.5);
      const double d2 = std::pow((x - mu1) * (x - mu1) + y * y, 1.5);
      a[i] += x + 2.0 * vy - mu1 * (x + mu) / d1 - mu * (x - mu1) / d2;
      a[st + i] += y - 2.0 * vx - mu1 * y / d1 - mu * y / d2;
    }
  }
};
inline constexpr double kArenstorfPeriod = 17.0652165601579625588917206249;
inline constexpr double kArenstorfVy = -2.00158510637908252240537862224;

struct Problem {
  std::string name;
  double T = 0.0;                     // end time
  double length = 1.0;                // state scale, for atol
  bool track_energy = false;          // max |dE/E| over the run is a measure
  std::vector<std::string> measures;  // names of the error measures
  std::function<SceneDesc()> scene;   // integrator and dt filled in by the runner
  std::function<void(System&)> add_kernels = [](System&) {};
  // Errors at T, in the order of `measures`; max_de is max |dE/E|.
  std::function<std::vector<double>(const System&, double max_de)> errors;
};

inline double px(const System& s, int c, std::size_t i) { return s.store().component(Attr::Position, c)[i]; }

inline Problem oscillator_problem() {
  Problem p;
  p.name = "oscillator";
  p.T = 10.0 * std::numbers::pi;  // five periods
  p.measures = {"global_error"};
  p.scene = [] { return test::oscillator_scene("rk4", 0.1); };
  p.errors = [T = p.T](const System& s, double) {
    const double v = s.store().component(Attr::Velocity, 0)[1];
    return std::vector<double>{std::hypot(px(s, 0, 1) - std::cos(T), v + std::sin(T))};
  };
  return p;
}

inline Problem kepler_problem(double e, int orbits) {
  Problem p;
  std::string ecc = std::to_string(e);  // "0.990000" -> "0.99"
  ecc.erase(ecc.find_last_not_of('0') + 1);
  p.name = "kepler_e" + ecc + "_" + std::to_string(orbits) + "orbit" + (orbits > 1 ? "s" : "");
  p.T = 2.0 * std::numbers::pi * orbits;
  p.track_energy = true;
  p.measures = {"position_error", "max_energy_error"};
  p.scene = [e] { return test::kepler_scene("rk4", 0.1, e); };
  // After whole orbits the body is back at pericentre (a(1 - e), 0).
  p.errors = [e](const System& s, double max_de) {
    return std::vector<double>{std::hypot(px(s, 0, 0) - (1.0 - e), px(s, 1, 0)), max_de};
  };
  return p;
}

inline Problem arenstorf_problem() {
  Problem p;
  p.name = "arenstorf";
  p.T = kArenstorfPeriod;
  p.measures = {"final_point_error"};
  p.scene = [] {
    SceneDesc s;
    s.system.dt = 0.1;
    s.bodies.push_back({.position = {0.994, 0, 0}, .velocity = {0, kArenstorfVy, 0}});
    return s;
  };
  p.add_kernels = [](System& sys) { sys.add_kernel(std::make_unique<ArenstorfField>()); };
  p.errors = [](const System& s, double) { return std::vector<double>{std::hypot(px(s, 0, 0) - 0.994, px(s, 1, 0))}; };
  return p;
}

// The stiff chain's exact solution: the alternating initial displacement
// expands in the normal modes sin(j k pi / (N+1)), each oscillating at w_j.
inline double chain_exact(int k, double t, double amplitude) {
  const int N = test::kChainMasses;
  double x = 0.0;
  for (int j = 1; j <= N; ++j) {
    double c = 0.0;
    for (int m = 1; m <= N; ++m) c += (m % 2 ? amplitude : -amplitude) * std::sin(j * m * std::numbers::pi / (N + 1));
    c *= 2.0 / (N + 1);
    x += c * std::sin(j * k * std::numbers::pi / (N + 1)) * std::cos(test::chain_omega(j) * t);
  }
  return x;
}

inline Problem stiff_chain_problem() {
  Problem p;
  p.name = "stiff_chain";
  p.T = 0.1;  // ~30 periods of the fastest mode
  p.length = 1e-3;
  p.measures = {"reference_error"};
  p.scene = [] { return test::stiff_chain_scene("rk4", 1e-4); };
  p.errors = [T = p.T](const System& s, double) {
    double e = 0.0;
    for (int k = 1; k <= test::kChainMasses; ++k)
      e = std::max(e, std::abs(px(s, 0, k) - 0.1 * k - chain_exact(k, T, 1e-3)));
    return std::vector<double>{e / 1e-3};  // relative to the amplitude
  };
  return p;
}

// A Plummer sphere of N = 1,000 under softened direct gravity (N-body
// units, eps = 0.01) for one time unit: no analytic answer, so the measure
// is the largest |dE/E| over the run.
// The smoke run (PARTIX_BENCH_TINY) takes N = 100: at N = 1,000 this one
// problem was 95% of its time, 25 minutes under AddressSanitizer.
inline Problem plummer_problem() {
  Problem p;
  const std::int64_t n = tiny() ? 100 : 1000;
  p.name = "plummer_n" + std::to_string(n);
  p.T = 1.0;
  p.track_energy = true;
  p.measures = {"max_energy_error"};
  p.scene = [n] {
    SceneDesc s;
    s.system.dt = 0.01;
    s.forces.push_back(GravityDesc{.solver = GravitySolver::Direct, .softening = 0.01});
    s.generators.push_back(PlummerDesc{.count = n});
    return s;
  };
  p.errors = [](const System&, double max_de) { return std::vector<double>{max_de}; };
  return p;
}

// The outer Solar System of scenes/outer_solar_system.toml over 200,000
// days (46 orbits of Jupiter): the measure is the largest distance of a
// body from the reference at T, ias15 at epsilon 1e-11 (within 1e-12 AU of
// 1e-12 there, and at 1e-12 the step can collapse under other compiler
// flags: the sanitizer build crawled),
// computed once in the run, and the largest |dE/E|.
inline SceneDesc outer_solar_system_scene() {
  return load_scene(std::string(PARTIX_SCENES_DIR) + "/outer_solar_system.toml");
}
inline const std::vector<Vec3>& outer_solar_system_reference(double T) {
  static const std::vector<Vec3> ref = [T] {
    SceneDesc s = outer_solar_system_scene();
    s.system.integrator = "ias15";
    s.system.dt = T / 100;
    s.system.integrator_options.ias15.epsilon = 1e-11;
    auto sys = build_system(s);
    while (sys->time() < T) sys->step_until(T);
    std::vector<Vec3> x;
    for (std::size_t i = 0; i < sys->store().size(); ++i) x.push_back({px(*sys, 0, i), px(*sys, 1, i), px(*sys, 2, i)});
    return x;
  }();
  return ref;
}
inline Problem outer_solar_system_problem() {
  Problem p;
  p.name = "outer_solar_system";
  p.T = 2e5;
  p.length = 30.0;  // AU: Neptune's distance
  p.track_energy = true;
  p.measures = {"position_error", "max_energy_error"};
  p.scene = [] { return outer_solar_system_scene(); };
  p.errors = [T = p.T](const System& s, double max_de) {
    const std::vector<Vec3>& ref = outer_solar_system_reference(T);
    double e = 0.0;
    for (std::size_t i = 0; i < ref.size(); ++i)
      e = std::max(e, std::hypot(px(s, 0, i) - ref[i].x, px(s, 1, i) - ref[i].y, px(s, 2, i) - ref[i].z));
    return std::vector<double>{e, max_de};
  };
  return p;
}

}  // namespace partix::bench
