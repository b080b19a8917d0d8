// Gravity: direct summation and Barnes-Hut on Plummer spheres. Counters:
// interactions_per_second and interactions_per_particle; Barnes-Hut also
// reports build and walk time per evaluation.
#include <oneapi/tbb/task_arena.h>
#include <sys/resource.h>

#include <string>

#include "bench_common.hpp"
#include "partix/partix_scene.hpp"

namespace {

using namespace partix;

std::unique_ptr<System> plummer_system(long n, const GravityDesc& g) {
  SceneDesc s;
  s.forces.push_back(g);
  s.generators.push_back(PlummerDesc{.count = n});
  return build_system(s);
}

void direct(benchmark::State& st) {
  const long n = st.range(0);
  oneapi::tbb::task_arena arena(static_cast<int>(st.range(1)));
  auto sys = plummer_system(n, {.solver = GravitySolver::Direct});
  std::vector<double> a(sys->store().vec_len());
  const ForceState fs{sys->store(), sys->store().vec(Attr::Position), sys->store().vec(Attr::Velocity), 0.0};
  for (auto _ : st) arena.execute([&] { sys->kernels()[0]->accumulate(fs, a.data()); });
  bench::rate(st, "interactions_per_second", static_cast<double>(n) * static_cast<double>(n));
  st.counters["interactions_per_particle"] = static_cast<double>(n);
}

void barnes_hut(benchmark::State& st, GravityPrecision precision) {
  const long n = st.range(0);
  oneapi::tbb::task_arena arena(static_cast<int>(st.range(2)));
  const int group = std::getenv("PARTIX_GROUP") ? std::atoi(std::getenv("PARTIX_GROUP")) : 64;
  const int leaf = std::getenv("PARTIX_LEAF") ? std::atoi(std::getenv("PARTIX_LEAF")) : 16;
  auto sys = plummer_system(n, {.theta = static_cast<double>(st.range(1)) / 100.0,
                                .leaf_size = leaf,
                                .group_size = group,
                                .precision = precision});
  sys->set_profiling(true);  // the tree build's time, below
  const auto& k = static_cast<const BarnesHutGravity&>(*sys->kernels()[0]);
  std::vector<double> a(sys->store().vec_len());
  const double* x = sys->store().vec(Attr::Position);
  const double* v = sys->store().vec(Attr::Velocity);
  // One derivative evaluation as the integrator asks for it: the system
  // builds its octree from the state, then the kernel walks it.
  double walk = 0;
  for (auto _ : st) {
    arena.execute([&] { sys->accelerations(x, v, 0.0, a.data()); });
    walk += k.stats().walk_s;
  }
  const double it = static_cast<double>(st.iterations());
  const Profile::Entry* tree = sys->profile().find("octree");
  const double build = tree ? tree->total_s : 0.0;
  bench::rate(st, "interactions_per_second", k.stats().interactions);
  st.counters["interactions_per_particle"] = k.stats().interactions / static_cast<double>(n);
  st.counters["build_s"] = build / it;
  st.counters["walk_s"] = walk / it;
  st.counters["tree_bytes_per_particle"] = sys->spatial_bytes_per_particle();
}

}  // namespace

int main(int argc, char** argv) {
  auto* d = benchmark::RegisterBenchmark("direct", direct);
  d->ArgNames({"N", "threads"})->UseRealTime()->Unit(benchmark::kMillisecond);
  for (long n : bench::sizes({1000, 3000, 10000, 30000}))
    for (long t : bench::thread_counts()) d->Args({n, t});
  for (auto [name, p] :
       {std::pair{"barnes_hut", GravityPrecision::Double}, std::pair{"barnes_hut_mixed", GravityPrecision::Mixed}}) {
    auto* b = benchmark::RegisterBenchmark(name, barnes_hut, p);
    b->ArgNames({"N", "theta", "threads"})->UseRealTime()->Unit(benchmark::kMillisecond);
    for (long n : bench::sizes({10000, 100000, 1000000}))
      for (long th : {50, 70})
        for (long t : bench::thread_counts()) b->Args({n, th, t});
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
}
