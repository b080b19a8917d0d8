// Boids: agent-steps per second for flocks of ~30 neighbours each in a
// periodic box, and the split of each step between neighbour search (the
// rebuild phase: grid build and reordering) and the rule kernel.
#include <oneapi/tbb/task_arena.h>

#include <cmath>

#include "bench_common.hpp"
#include "partix/partix_scene.hpp"
#include "partix/spatial/neighbors.hpp"

namespace {

using namespace partix;

// Box side for a mean of `neighbours` within r = 1 at n agents (3D).
double box_side(long n, double neighbours) {
  return std::cbrt(static_cast<double>(n) * (4.0 / 3.0) * 3.141592653589793 / neighbours);
}

void boids(benchmark::State& st) {
  const long n = st.range(0);
  oneapi::tbb::task_arena arena(static_cast<int>(st.range(1)));
  const double L = box_side(n, 30.0);
  SceneDesc s;
  s.system.dt = 0.05;
  s.system.integrator = "semi-implicit-euler";
  s.forces.push_back(BoidsDesc{.radius = 1.0,
                               .separation_radius = 0.4,
                               .alignment = 2.0,
                               .cohesion = 0.5,
                               .fov_cos = std::cos(150.0 * 3.141592653589793 / 180.0),
                               .max_force = 5.0,
                               .min_speed = 1.0,
                               .max_speed = 2.0,
                               .noise = 0.02,
                               .box_max = {L, L, L}});
  s.generators.push_back(UniformBoxDesc{.count = n, .max = {L, L, L}, .speed = 1.5});
  auto sys = build_system(s);
  sys->set_profiling(true);
  sys->set_arena(&arena);
  sys->step();  // first build and first reordering outside the timing
  const Profile before = sys->profile();
  for (auto _ : st) sys->step();
  auto delta = [&](const char* name) {
    const auto* e = sys->profile().find(name);
    const auto* b = before.find(name);
    return (e ? e->total_s : 0.0) - (b ? b->total_s : 0.0);
  };
  const double it = static_cast<double>(st.iterations());
  bench::rate(st, "agent_steps_per_second", static_cast<double>(n));
  st.counters["search_s"] = delta("rebuild") / it;
  st.counters["rules_s"] = delta("boids") / it;
  st.counters["step_s"] = delta("step") / it;
  st.counters["bytes_per_agent"] =
      static_cast<double>(sys->store().bytes_per_particle()) + sys->neighbors()->bytes_per_particle();
}

}  // namespace

int main(int argc, char** argv) {
  auto* b = benchmark::RegisterBenchmark("boids", boids);
  b->ArgNames({"N", "threads"})->UseRealTime()->Unit(benchmark::kMillisecond);
  for (long n : bench::sizes({10000, 100000, 1000000}))
    for (long t : bench::thread_counts()) b->Args({n, t});
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
}
