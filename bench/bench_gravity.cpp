// Gravity: direct summation and Barnes-Hut on Plummer spheres. Counters:
// interactions_per_second and interactions_per_particle; Barnes-Hut also
// reports build and walk time per evaluation.
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/task_arena.h>
#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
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

// Relative force errors |a - a_direct| / |a_direct| at every target up to
// N = 10,000 and at 2,000 spread over the store above, against softened direct
// summation in double over every source: the accuracy beside each time.
std::vector<double> force_errors(const System& sys, const double* a, double eps) {
  const ParticleStore& st = sys.store();
  const std::size_t n = st.size(), s = st.stride(), samples = n <= 10000 ? n : 2000;
  const double* x = st.vec(Attr::Position);
  std::vector<double> err(samples);
  oneapi::tbb::parallel_for(std::size_t{0}, samples, [&](std::size_t k) {
    const std::size_t i = k * (n / samples);
    double r[3] = {0, 0, 0};
    for (std::size_t j = 0; j < n; ++j) {
      const double dx = x[j] - x[i], dy = x[s + j] - x[s + i], dz = x[2 * s + j] - x[2 * s + i];
      const double r2 = dx * dx + dy * dy + dz * dz + eps * eps;
      if (j == i || r2 == 0.0) continue;
      const double w = st.mass(j) / (r2 * std::sqrt(r2));
      r[0] += w * dx, r[1] += w * dy, r[2] += w * dz;
    }
    const double d[3] = {a[i] - r[0], a[s + i] - r[1], a[2 * s + i] - r[2]};
    err[k] = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) / std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
  });
  std::sort(err.begin(), err.end());
  return err;
}

double quantile(const std::vector<double>& sorted, double q) {
  return sorted[std::min(sorted.size() - 1, static_cast<std::size_t>(q * static_cast<double>(sorted.size())))];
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
  const std::vector<double> err = force_errors(*sys, a.data(), 0.01);
  st.counters["error_median"] = quantile(err, 0.5);
  st.counters["error_p99"] = quantile(err, 0.99);
}

// Opening angles in hundredths: 50 and 70, or PARTIX_THETAS="50,60,65".
std::vector<long> thetas() {
  const char* env = std::getenv("PARTIX_THETAS");
  if (!env) return {50, 70};
  std::vector<long> out;
  for (const char* p = env; *p;) {
    char* end = nullptr;
    const long v = std::strtol(p, &end, 10);
    if (end == p || v <= 0 || v > 200) {
      std::fprintf(stderr, "PARTIX_THETAS: expected comma-separated integers in 1..200 (hundredths), got '%s'\n", env);
      std::exit(2);
    }
    out.push_back(v);
    p = *end == ',' ? end + 1 : end;
  }
  return out;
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
      for (long th : thetas())
        for (long t : bench::thread_counts()) b->Args({n, th, t});
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
}
