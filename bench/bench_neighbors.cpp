// Neighbour search throughput: neighbours found per second, build included,
// for partix's grid and k-d tree and for nanoflann used directly (queries
// in input order and in cell order). Same points, same threads, one run.
//
//   build/bin/bench_neighbors --benchmark_format=json > neighbors.json
//
// Names: METHOD/DISTRIBUTION/N/k/threads, k the mean neighbour count the
// radius is chosen for (uniform: in a unit cube; Plummer: from the mean
// density a particle sees, 0.0440 N for scale radius 1).
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/task_arena.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <map>
#include <string>
#include <tuple>

#include "../tests/neighbor_points.hpp"
#include "bench_common.hpp"
#include "partix/spatial/kdtree.hpp"
#include "partix/spatial/uniform_grid.hpp"

namespace {

using partix::PointsView;
using partix::test::Points;

// A query costs ~1 us (30-100 neighbours): 256 queries a task.
constexpr std::size_t kQueryGrain = 256;

struct Case {
  Points pts;
  double r = 0.0;
  std::vector<std::uint32_t> cell_order;  // for the *_cell_order variants
};

const Case& make_case(bool plummer, std::size_t n, double k) {
  static std::map<std::tuple<bool, std::size_t, double>, Case> cache;
  auto key = std::tuple{plummer, n, k};
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  Case c;
  c.pts = plummer ? partix::test::plummer(n, 7) : partix::test::uniform_cube(n, 7);
  c.r = plummer ? std::cbrt(k / (4.0 / 3.0 * 3.141592653589793 * 0.04395 * static_cast<double>(n)))
                : partix::test::radius_for_mean(n, k);
  partix::UniformGrid g;
  g.build(c.pts.view(), c.r);
  c.cell_order.assign(g.order().begin(), g.order().end());
  return cache.emplace(key, std::move(c)).first->second;
}

// Runs queries(i) for every i (in `order` if given) in parallel and returns
// the neighbours found.
template <class Q>
std::uint64_t all_queries(std::size_t n, const std::vector<std::uint32_t>* order, Q&& query) {
  std::atomic<std::uint64_t> found{0};
  oneapi::tbb::parallel_for(oneapi::tbb::blocked_range<std::size_t>(0, n, kQueryGrain), [&](const auto& r) {
    std::uint64_t local = 0;
    for (std::size_t k = r.begin(); k < r.end(); ++k) local += query(order ? (*order)[k] : k);
    found += local;
  });
  return found.load();
}

// Times build + queries; sets neighbors_per_second and bytes_per_particle.
template <class Run>
void timed(benchmark::State& st, Run&& run) {
  oneapi::tbb::task_arena arena(static_cast<int>(st.range(2)));
  double neighbours = 0.0, bytes = 0.0;
  for (auto _ : st) {
    const auto t0 = std::chrono::steady_clock::now();
    arena.execute([&] {
      const auto [found, b] = run();
      neighbours = static_cast<double>(found);
      bytes = static_cast<double>(b);
    });
    st.SetIterationTime(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  const double n = static_cast<double>(st.range(0));
  partix::bench::rate(st, "neighbors_per_second", neighbours);
  st.counters["mean_neighbors"] = neighbours / n;
  st.counters["bytes_per_particle"] = bytes / n;
}

template <bool Plummer, bool CellOrder>
void grid(benchmark::State& st) {
  const Case& c = make_case(Plummer, static_cast<std::size_t>(st.range(0)), static_cast<double>(st.range(1)));
  // The cell-order variant is the store after partix's periodic reordering.
  Points sorted;
  if (CellOrder) {
    sorted = partix::test::make_points(c.pts.n);
    for (std::size_t i = 0; i < c.pts.n; ++i)
      for (int a = 0; a < 3; ++a) sorted.x[a * c.pts.n + i] = c.pts.x[a * c.pts.n + c.cell_order[i]];
  }
  const PointsView v = CellOrder ? sorted.view() : c.pts.view();
  partix::UniformGrid g;
  timed(st, [&] {
    g.build(v, c.r);
    // Queries in the grid's own cell order: consecutive queries share cells.
    const std::vector<std::uint32_t> order(g.order().begin(), g.order().end());
    const std::uint64_t found = all_queries(v.n, &order, [&](std::size_t i) {
      std::uint64_t m = 0;
      g.for_each_neighbor(v, i, c.r, [&](std::uint32_t, double, double, double, double) { ++m; });
      return m;
    });
    return std::pair{found, g.bytes()};
  });
}

template <bool Plummer, bool CellOrder>
void kdtree(benchmark::State& st) {
  const Case& c = make_case(Plummer, static_cast<std::size_t>(st.range(0)), static_cast<double>(st.range(1)));
  const PointsView v = c.pts.view();
  partix::KdTree t;
  timed(st, [&] {
    t.build(v);
    const std::uint64_t found = all_queries(v.n, CellOrder ? &c.cell_order : nullptr, [&](std::size_t i) {
      std::uint64_t m = 0;
      t.for_each_neighbor(v, i, c.r, [&](std::uint32_t, double, double, double, double) { ++m; });
      return m;
    });
    return std::pair{found, t.bytes()};
  });
}

// nanoflann as its documentation uses it: its own radiusSearch filling a
// vector of (index, d2) matches per query (self included, so not counted).
template <bool Plummer, bool CellOrder>
void nanoflann_direct(benchmark::State& st) {
  const Case& c = make_case(Plummer, static_cast<std::size_t>(st.range(0)), static_cast<double>(st.range(1)));
  partix::SoaCloud cloud{c.pts.view()};
  timed(st, [&] {
    partix::KdIndex index(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(10));
    const double r2 = c.r * c.r;
    const std::uint64_t found = all_queries(c.pts.n, CellOrder ? &c.cell_order : nullptr, [&](std::size_t i) {
      thread_local std::vector<std::pair<std::uint32_t, double>> matches;
      const double q[3] = {cloud.p(i, 0), cloud.p(i, 1), cloud.p(i, 2)};
      const std::size_t m = index.radiusSearch(q, r2, matches, nanoflann::SearchParams(32, 0.0f, false));
      return static_cast<std::uint64_t>(m - 1);
    });
    return std::pair{found, index.usedMemory(index)};
  });
}

}  // namespace

int main(int argc, char** argv) {
  using Fn = void (*)(benchmark::State&);
  const std::pair<std::string, Fn> methods[] = {
      {"grid", grid<false, false>},
      {"grid_cell_order", grid<false, true>},
      {"kdtree", kdtree<false, false>},
      {"kdtree_cell_order", kdtree<false, true>},
      {"nanoflann_input_order", nanoflann_direct<false, false>},
      {"nanoflann_cell_order", nanoflann_direct<false, true>},
      {"grid", grid<true, false>},
      {"grid_cell_order", grid<true, true>},
      {"kdtree", kdtree<true, false>},
      {"kdtree_cell_order", kdtree<true, true>},
      {"nanoflann_input_order", nanoflann_direct<true, false>},
      {"nanoflann_cell_order", nanoflann_direct<true, true>},
  };
  int m = 0;
  for (const auto& [method, fn] : methods) {
    const std::string name = method + (m++ < 6 ? "/uniform" : "/plummer");
    auto* b = benchmark::RegisterBenchmark(name.c_str(), fn);
    b->ArgNames({"N", "k", "threads"})->UseManualTime()->Unit(benchmark::kMillisecond);
    // Half a second of runs: one iteration at N = 1e6 (seconds each), a few at 1e5.
    if (partix::bench::tiny())
      b->Iterations(1);
    else
      b->MinTime(0.5);
    for (long n : partix::bench::sizes({100'000, 1'000'000}))
      for (long k : {30L, 100L})
        for (long t : partix::bench::thread_counts())
          // One thread only where the scaling is reported (N = 1e6, k = 30).
          if (t == 2 || partix::bench::tiny() || (n == 1'000'000 && k == 30)) b->Args({n, k, t});
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
}
