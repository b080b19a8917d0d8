// Granular contacts on the benchmark packing (granular_packing.hpp): whole
// steps of leapfrog with Hooke contacts, history and friction, at N = 1e5
// and 1e6 on 1 and 2 threads. Counters: particle_steps_per_second,
// contacts_per_second (each pair counted from both sides, though each is
// evaluated once),
// contacts_per_particle, bytes_per_particle (store, neighbour lists and
// contact history), and the split of a step into neighbour search, contact
// force and the rest (integration, history update).
//
//   bench_granular --write-lammps FILE N   writes the packing for LAMMPS
//   (bench/lammps/run.sh runs both and prints the ratio).
#include <oneapi/tbb/task_arena.h>

#include <cstring>
#include <string>

#include "bench_common.hpp"
#include "granular_packing.hpp"

namespace {

using namespace partix;

void granular(benchmark::State& st) {
  const long n = st.range(0);
  const int threads = static_cast<int>(st.range(1));
  const bench::Packing p = bench::bcc_packing(n);
  auto sys = bench::packing_system(p, threads);
  sys->set_profiling(true);
  sys->step();  // neighbour lists and history in place
  const Profile before = sys->profile();
  long steps = 0;
  for (auto _ : st) {
    sys->step();
    ++steps;
  }
  const double np = static_cast<double>(sys->store().size());
  const auto* g = static_cast<const Granular*>(sys->kernels()[0].get());
  const double contacts = 2.0 * static_cast<double>(g->contact_count());
  bench::rate(st, "particle_steps_per_second", np);
  bench::rate(st, "contacts_per_second", contacts);
  st.counters["N"] = np;
  st.counters["contacts_per_particle"] = contacts / np;
  const double store = static_cast<double>(sys->store().bytes_per_particle());
  st.counters["bytes_per_particle"] = store + sys->spatial_bytes_per_particle() + static_cast<double>(g->bytes()) / np;
  auto spent = [&](const char* name) { return bench::seconds_since(sys->profile(), before, name); };
  const double total = spent("step");
  if (total > 0.0) {
    st.counters["share_neighbours"] = spent("rebuild") / total;
    st.counters["share_contacts"] = spent("granular") / total;
    st.counters["share_rest"] = 1.0 - (spent("rebuild") + spent("granular")) / total;
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 4 && std::strcmp(argv[1], "--write-lammps") == 0) {
    const bench::Packing p = bench::bcc_packing(std::stol(argv[3]));
    bench::write_lammps_data(p, argv[2]);
    std::printf("%zu spheres, box %.17g\n", p.x.size(), p.box());
    return 0;
  }
  auto* b = benchmark::RegisterBenchmark("granular", granular);
  b->ArgNames({"N", "threads"})->UseRealTime()->Unit(benchmark::kMillisecond);
  for (long n : bench::sizes({100000, 1000000}))
    for (long t : bench::thread_counts()) b->Args({n, t});
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
}
