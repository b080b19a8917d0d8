// Position Based Fluids: whole steps of a cube of liquid collapsing in a
// tank twice as wide (scenes/fluid_1m.toml at N particles), at N = 1e5
// and 1e6, 4 iterations, 1 and 2 threads. Counters:
// particle_steps_per_second, neighbours_per_particle, bytes_per_particle
// (store, grid, the kernel's neighbour lists and scratch), and the split of
// a step into neighbour search (the grid's rebuild and the kernel's lists),
// the constraint iterations, viscosity, and the rest (integration,
// colliders).
#include <cmath>

#include "bench_common.hpp"
#include "partix/partix_scene.hpp"

namespace {

using namespace partix;

std::unique_ptr<System> fluid_system(long n, int iterations, int threads) {
  SceneDesc s;
  s.system.dt = 5e-4;
  s.system.integrator = "semi-implicit-euler";
  s.system.threads = threads;
  const double spacing = 0.004;
  s.system.uniform_mass = 1000.0 * spacing * spacing * spacing;
  const double side = spacing * std::round(std::cbrt(static_cast<double>(n)));
  s.generators.push_back(FluidBlockDesc{.min = {0, 0, 0}, .max = {side, side, side}, .spacing = spacing});
  s.forces.push_back(UniformFieldDesc{.g = {0, 0, -9.81}});
  s.forces.push_back(PbfDesc{.smoothing_length = 2.0 * spacing, .rest_density = 1000.0, .iterations = iterations});
  s.colliders.push_back(BoxDesc{.min = {0, 0, 0}, .max = {2 * side, 2 * side, 2 * side}, .restitution = 0.0});
  return build_system(s);
}

void pbf(benchmark::State& st) {
  auto sys = fluid_system(st.range(0), static_cast<int>(st.range(1)), static_cast<int>(st.range(2)));
  sys->set_profiling(true);
  sys->step();  // buffers in place
  const Profile before = sys->profile();
  for (auto _ : st) sys->step();
  const double np = static_cast<double>(sys->store().size());
  const auto* k = static_cast<const Pbf*>(sys->kernels()[1].get());
  bench::rate(st, "particle_steps_per_second", np);
  st.counters["N"] = np;
  st.counters["neighbours_per_particle"] = static_cast<double>(k->neighbour_pairs()) / np;
  const double store = static_cast<double>(sys->store().bytes_per_particle() + 16 * 3);  // with the last good state
  st.counters["bytes_per_particle"] = store + sys->spatial_bytes_per_particle() + static_cast<double>(k->bytes()) / np;
  auto spent = [&](const char* name) { return bench::seconds_since(sys->profile(), before, name); };
  const double total = spent("step");
  if (total > 0.0) {
    const double nb = spent("rebuild") + spent("pbf_neighbours");
    st.counters["share_neighbours"] = nb / total;
    st.counters["share_constraint"] = spent("pbf_constraint") / total;
    st.counters["share_viscosity"] = spent("pbf_viscosity") / total;
    st.counters["share_rest"] = 1.0 - (nb + spent("pbf_constraint") + spent("pbf_viscosity")) / total;
  }
}

}  // namespace

int main(int argc, char** argv) {
  auto* b = benchmark::RegisterBenchmark("pbf", pbf);
  b->ArgNames({"N", "iterations", "threads"})->UseRealTime()->Unit(benchmark::kMillisecond);
  for (long n : bench::sizes({100000, 1000000}))
    for (long t : bench::thread_counts()) b->Args({n, 4, t});
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
}
