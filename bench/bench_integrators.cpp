// Integrator update throughput: particles advanced per second for each
// method under a uniform field (the kernel is trivial, so this measures the
// integrator's whole-state vector algebra and the step's overhead).
#include <oneapi/tbb/task_arena.h>

#include <string>

#include "bench_common.hpp"
#include "partix/partix_scene.hpp"

namespace {

std::unique_ptr<partix::System> uniform_field_system(const std::string& method, long n, bool rollback) {
  partix::SceneDesc s;
  s.system.dt = 1e-3;
  s.system.integrator = method;
  s.system.rollback = rollback;
  s.forces.push_back(partix::UniformFieldDesc{});
  auto sys = partix::build_system(s);
  partix::ParticleStore& st = sys->store();
  st.add(static_cast<std::size_t>(n));
  for (long i = 0; i < n; ++i) {
    st.component(partix::Attr::Position, 0)[i] = 1e-6 * static_cast<double>(i);
    st.component(partix::Attr::Velocity, 2)[i] = 1.0;
  }
  return sys;
}

void integrate(benchmark::State& st, std::string method, bool rollback) {
  const long n = st.range(0);
  oneapi::tbb::task_arena arena(static_cast<int>(st.range(1)));
  auto sys = uniform_field_system(method, n, rollback);
  sys->set_arena(&arena);
  sys->step();  // first touch and workspace allocation outside the timing
  for (auto _ : st) sys->step();
  partix::bench::rate(st, "particles_per_second", static_cast<double>(n));
}

}  // namespace

int main(int argc, char** argv) {
  // integrate/: the default step, which keeps the last good state (the new
  // state goes to spare blocks); integrate_in_place/: simulation.rollback
  // = false, the cost of that guarantee by difference.
  for (auto [prefix, rollback] : {std::pair{"integrate/", true}, std::pair{"integrate_in_place/", false}})
    for (std::string_view m : partix::integrator_names()) {
      auto* b = benchmark::RegisterBenchmark((prefix + std::string(m)).c_str(), integrate, std::string(m), rollback);
      b->ArgNames({"N", "threads"})->UseRealTime()->Unit(benchmark::kMillisecond);
      for (long n : partix::bench::sizes({1'000'000}))
        for (long t : partix::bench::thread_counts()) b->Args({n, t});
    }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
}
