// Coulomb forces on a neutral plasma (uniform box, charges +1 and -1):
// direct summation and the tree at N = 1e4 to 1e6. Counters:
// interactions_per_second and seconds_per_evaluation; the tree also
// reports its accuracy at that theta (median and 99th percentile of the
// relative force error over 1,000 sampled particles, against a direct sum
// for them).
#include <oneapi/tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <string>

#include "bench_common.hpp"
#include "partix/partix_scene.hpp"

namespace {

using namespace partix;

std::unique_ptr<System> plasma(long n, const CoulombDesc& c) {
  SceneDesc s;
  s.forces.push_back(c);
  GeneratorDesc g(UniformBoxDesc{.count = n, .min = {0, 0, 0}, .max = {1, 1, 1}, .speed = 0.0});
  g.set = {AttributeFill::cycle(Attr::Charge, {1.0, -1.0})};
  s.generators.push_back(g);
  return build_system(s);
}

void direct(benchmark::State& st) {
  const long n = st.range(0);
  oneapi::tbb::task_arena arena(static_cast<int>(st.range(1)));
  auto sys = plasma(n, {.solver = CoulombSolver::Direct});
  std::vector<double> a(sys->store().vec_len());
  const ForceState fs{sys->store(), sys->store().vec(Attr::Position), sys->store().vec(Attr::Velocity), 0.0};
  for (auto _ : st) arena.execute([&] { sys->kernels()[0]->accumulate(fs, a.data()); });
  bench::rate(st, "interactions_per_second", static_cast<double>(n) * static_cast<double>(n));
  st.counters["seconds_per_evaluation"] = benchmark::Counter(static_cast<double>(st.iterations()),
                                                             benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

// Exact accelerations (k = 1, m = 1) of every 1 in n/1000 particles: the
// reference of the tree's accuracy, computed once per N.
struct Reference {
  std::vector<std::size_t> ids;
  std::vector<double> a;  // 3 per sampled particle
};

const Reference& reference(long n, const ParticleStore& s) {
  static std::map<long, Reference> cache;
  auto it = cache.find(n);
  if (it != cache.end()) return it->second;
  Reference r;
  const std::size_t st = s.stride(), step = std::max<std::size_t>(1, static_cast<std::size_t>(n) / 1000);
  const double* x = s.vec(Attr::Position);
  const double* q = s.scalar(Attr::Charge);
  for (std::size_t i = 0; i < static_cast<std::size_t>(n); i += step) {
    double e[3] = {0, 0, 0};
    for (std::size_t j = 0; j < static_cast<std::size_t>(n); ++j) {
      if (j == i) continue;
      const double d[3] = {x[i] - x[j], x[st + i] - x[st + j], x[2 * st + i] - x[2 * st + j]};
      const double r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2], inv = 1.0 / std::sqrt(r2);
      for (int c = 0; c < 3; ++c) e[c] += q[j] * d[c] * inv * inv * inv;
    }
    r.ids.push_back(i);
    for (int c = 0; c < 3; ++c) r.a.push_back(q[i] * e[c]);
  }
  return cache.emplace(n, std::move(r)).first->second;
}

void tree(benchmark::State& st) {
  const long n = st.range(0);
  const double theta = static_cast<double>(st.range(1)) / 100.0;
  oneapi::tbb::task_arena arena(static_cast<int>(st.range(2)));
  auto sys = plasma(n, {.solver = CoulombSolver::Tree, .theta = theta});
  const auto& k = static_cast<const TreeCoulomb&>(*sys->kernels()[0]);
  std::vector<double> a(sys->store().vec_len());
  const double* x = sys->store().vec(Attr::Position);
  const double* v = sys->store().vec(Attr::Velocity);
  // One derivative evaluation as an integrator asks for it: the system
  // builds the octree from the state, then the kernel computes its charge
  // moments and walks it.
  for (auto _ : st) arena.execute([&] { sys->accelerations(x, v, 0.0, a.data()); });
  bench::rate(st, "interactions_per_second", k.stats().interactions);
  st.counters["interactions_per_particle"] = k.stats().interactions / static_cast<double>(n);
  st.counters["seconds_per_evaluation"] = benchmark::Counter(static_cast<double>(st.iterations()),
                                                             benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  const Reference& ref = reference(n, sys->store());
  std::vector<double> err;
  const std::size_t stride = sys->store().stride();
  for (std::size_t s = 0; s < ref.ids.size(); ++s) {
    const std::size_t i = ref.ids[s];
    double d2 = 0.0, r2 = 0.0;
    for (int c = 0; c < 3; ++c) {
      const double d = a[c * stride + i] - ref.a[3 * s + c];
      d2 += d * d, r2 += ref.a[3 * s + c] * ref.a[3 * s + c];
    }
    err.push_back(std::sqrt(d2 / r2));
  }
  std::sort(err.begin(), err.end());
  st.counters["median_error"] = err[err.size() / 2];
  st.counters["p99_error"] = err[err.size() * 99 / 100];
}

}  // namespace

int main(int argc, char** argv) {
  auto* d = benchmark::RegisterBenchmark("coulomb_direct", direct);
  d->ArgNames({"N", "threads"})->UseRealTime()->Unit(benchmark::kMillisecond);
  // Direct summation at 1e6 would take minutes an evaluation: up to 1e5.
  for (long n : bench::sizes({10000, 100000}))
    for (long t : bench::thread_counts()) d->Args({n, t});
  auto* b = benchmark::RegisterBenchmark("coulomb_tree", tree);
  b->ArgNames({"N", "theta", "threads"})->UseRealTime()->Unit(benchmark::kMillisecond);
  for (long n : bench::sizes({10000, 100000, 1000000}))
    for (long th : {30, 50, 70})
      for (long t : bench::thread_counts()) b->Args({n, th, t});
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
}
