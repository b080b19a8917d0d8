// Particle store throughput at N = 1e6: add, remove (compacting a random
// half) and reorder (a random permutation), 1 and 2 threads.
#include <oneapi/tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <numeric>
#include <random>

#include "bench_common.hpp"
#include "partix/core/particle_store.hpp"

namespace {

using partix::Attr;
using partix::ParticleStore;

// The attributes of a typical granular scene: all of the standard ones.
ParticleStore full_store(std::size_t n) {
  ParticleStore s;
  s.allocate({Attr::Mass, Attr::Radius, Attr::Age, Attr::Lifetime, Attr::Pinned});
  s.add(n);
  return s;
}

// One identity permutation first: the store's scratch buffers exist and
// are touched, as they are after the first step of a simulation.
void warm(ParticleStore& s) {
  std::vector<std::uint32_t> id(s.size());
  std::iota(id.begin(), id.end(), 0u);
  s.permute(id);
}

template <class Setup, class Op>
void timed(benchmark::State& st, Setup&& setup, Op&& op) {
  oneapi::tbb::task_arena arena(static_cast<int>(st.range(1)));
  const auto n = static_cast<std::size_t>(st.range(0));
  for (auto _ : st) {
    auto ctx = setup(n);
    const auto t0 = std::chrono::steady_clock::now();
    arena.execute([&] { op(ctx); });
    st.SetIterationTime(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    benchmark::DoNotOptimize(ctx);
  }
  partix::bench::rate(st, "particles_per_second", static_cast<double>(n));
}

// Steady state, as an emitter sees it: capacity already there.
void store_add(benchmark::State& st) {
  timed(
      st,
      [](std::size_t n) {
        ParticleStore s = full_store(n);
        std::vector<std::uint8_t> none(n, 0);
        s.compact(none);  // empty again, capacity and scratch kept
        return std::make_pair(std::move(s), n);
      },
      [](auto& c) { c.first.add(c.second); });
}

void store_remove(benchmark::State& st) {
  timed(
      st,
      [](std::size_t n) {
        std::vector<std::uint8_t> keep(n);
        std::mt19937 rng(1);
        for (auto& k : keep) k = rng() & 1;
        ParticleStore s = full_store(n);
        warm(s);
        return std::make_pair(std::move(s), keep);
      },
      [](auto& c) { c.first.compact(c.second); });
}

void store_reorder(benchmark::State& st) {
  timed(
      st,
      [](std::size_t n) {
        std::vector<std::uint32_t> perm(n);
        std::iota(perm.begin(), perm.end(), 0u);
        std::shuffle(perm.begin(), perm.end(), std::mt19937(2));
        ParticleStore s = full_store(n);
        warm(s);
        return std::make_pair(std::move(s), perm);
      },
      [](auto& c) { c.first.permute(c.second); });
}

}  // namespace

int main(int argc, char** argv) {
  using Fn = void (*)(benchmark::State&);
  const std::pair<const char*, Fn> cases[] = {
      {"store/add", store_add}, {"store/remove", store_remove}, {"store/reorder", store_reorder}};
  for (auto [name, fn] : cases) {
    auto* b = benchmark::RegisterBenchmark(name, fn);
    // Fixed iterations: each one's set-up (a fresh store of N) is far longer
    // than the timed operation, and the default min-time rule would repeat
    // it for minutes.
    b->ArgNames({"N", "threads"})
        ->UseManualTime()
        ->Unit(benchmark::kMillisecond)
        ->Iterations(partix::bench::tiny() ? 1 : 20);
    for (long n : partix::bench::sizes({1'000'000}))
      for (long t : partix::bench::thread_counts()) b->Args({n, t});
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
}
