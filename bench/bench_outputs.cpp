// What outputs cost beside the work they record: one HDF5 snapshot (and
// one CSV snapshot) of a Plummer sphere against one Barnes-Hut force
// evaluation of the same particles at theta = 0.5, and a density picture
// of them. The target: a snapshot of N = 1e6 takes less than one
// Barnes-Hut step (compare snapshot_hdf5 with barnes_hut_step at the same N).
#include <filesystem>
#include <string>

#include "bench_common.hpp"
#include "partix/partix_scene.hpp"

namespace {

using namespace partix;

std::unique_ptr<System> plummer(long n) {
  SceneDesc s;
  s.forces.push_back(GravityDesc{.theta = 0.5});
  s.generators.push_back(PlummerDesc{.count = n});
  auto sys = build_system(s);
  sys->ensure_accelerations();
  return sys;
}

std::string scratch(const char* name) {
  return (std::filesystem::temp_directory_path() / ("partix_bench_" + std::string(name))).string();
}

void barnes_hut_step(benchmark::State& st) {
  auto sys = plummer(st.range(0));
  std::vector<double> a(sys->store().vec_len());
  const double* x = sys->store().vec(Attr::Position);
  const double* v = sys->store().vec(Attr::Velocity);
  for (auto _ : st) sys->accelerations(x, v, 0.0, a.data());
  bench::rate(st, "particles_per_second", static_cast<double>(st.range(0)));
}

void snapshot_hdf5(benchmark::State& st) {
  auto sys = plummer(st.range(0));
  const std::string path = scratch("snapshot.hdf5");
  for (auto _ : st) write_snapshot_hdf5(*sys, path);
  st.counters["bytes"] = static_cast<double>(std::filesystem::file_size(path));
  bench::rate(st, "bytes_per_second", static_cast<double>(std::filesystem::file_size(path)));
  std::filesystem::remove(path);
}

void snapshot_csv(benchmark::State& st) {
  auto sys = plummer(st.range(0));
  const std::string path = scratch("snapshot.csv");
  for (auto _ : st) write_snapshot_csv(*sys, path);
  st.counters["bytes"] = static_cast<double>(std::filesystem::file_size(path));
  std::filesystem::remove(path);
}

void render_density(benchmark::State& st) {
  auto sys = plummer(st.range(0));
  for (auto _ : st) {
    Image img = render(RenderInput::of(sys->store()), {.width = 1024, .height = 1024});
    benchmark::DoNotOptimize(img.rgb.data());
  }
}

const std::vector<long> kSizes = bench::sizes({100000, 1000000});

}  // namespace

BENCHMARK(barnes_hut_step)->ArgsProduct({kSizes})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(snapshot_hdf5)->ArgsProduct({kSizes})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(snapshot_csv)->ArgsProduct({kSizes})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(render_density)->ArgsProduct({kSizes})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_MAIN();
