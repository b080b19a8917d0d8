// The distributed engine's cost per step under mpirun: one row (rank 0) of
// wall time, force time per rank (slowest and mean, MPI waits excluded),
// time in the exchange's MPI calls, bytes sent, work balance.
//   mpirun -np P bench_mpi [galaxy|plummer|flock] N [steps] [--weak] [--plain] [--threads T] [--csv FILE]
// N is the total (with --weak, the particles a rank); --plain times the
// one-process engine without MPI instead (one rank; its row's scaling is
// "plain", its force time the whole step's). bench/mpi_scaling.py
// runs P = 1, 2, 4 strong and weak and fits the communication model in the
// README. PARTIX_BENCH_TINY=1: N = 2000, 2 steps (the test suite's smoke run).
#include <mpi.h>
#include <oneapi/tbb/global_control.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <string>

#include "partix/mpi/distributed.hpp"
#include "partix/partix_scene.hpp"

namespace {

partix::SceneDesc scene_of(const std::string& kind, std::int64_t n) {
  using namespace partix;
  if (kind == "galaxy") {
    SceneDesc s = load_scene(std::string(PARTIX_SCENES_DIR) + "/galaxy.toml");
    auto* g = s.generators[0].get_if<DiskGalaxyDesc>();
    g->disk_count = 6 * n / 10, g->bulge.count = n / 10, g->halo.count = n - 6 * n / 10 - n / 10;
    return s;
  }
  if (kind == "flock") {
    // flock.toml's density (100,000 agents in 24^3), its box scaled with N.
    SceneDesc s = load_scene(std::string(PARTIX_SCENES_DIR) + "/flock.toml");
    auto* b = s.forces[0].get_if<BoidsDesc>();
    auto* g = s.generators[0].get_if<UniformBoxDesc>();
    const double side = 24.0 * std::cbrt(static_cast<double>(n) / 1e5);
    b->box_max = {side, side, side};
    g->max = b->box_max;
    g->count = n;
    return s;
  }
  SceneDesc s = load_scene(std::string(PARTIX_SCENES_DIR) + "/plummer.toml");
  s.generators[0].get_if<PlummerDesc>()->count = n;
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int rank = 0, ranks = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  std::string kind = "galaxy", csv;
  std::int64_t n = 100000, steps = 5;
  bool weak = false, plain = false;
  int positional = 0, threads = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--weak")
      weak = true;
    else if (a == "--plain")
      plain = true;
    else if (a == "--threads" && i + 1 < argc)
      threads = std::atoi(argv[++i]);
    else if (a == "--csv" && i + 1 < argc)
      csv = argv[++i];
    else if (positional == 0)
      kind = a, ++positional;
    else if (positional == 1)
      n = std::atoll(a.c_str()), ++positional;
    else
      steps = std::atoll(a.c_str());
  }
  if (std::getenv("PARTIX_BENCH_TINY")) n = 2000, steps = 2;
  const std::int64_t total = weak ? n * ranks : n;
  std::unique_ptr<oneapi::tbb::global_control> limit;
  if (threads > 0)
    limit = std::make_unique<oneapi::tbb::global_control>(oneapi::tbb::global_control::max_allowed_parallelism,
                                                          static_cast<std::size_t>(threads));
  int rc = 0;
  if (plain) {
    // The one-process engine without MPI on the same scene: the baseline
    // of what the distributed kernels cost on one rank.
    if (ranks != 1) {
      if (rank == 0) std::fputs("bench_mpi: --plain runs on one rank\n", stderr);
      MPI_Finalize();
      return 64;
    }
    try {
      auto sys = partix::build_system(scene_of(kind, total));
      sys->step();
      const auto t0 = std::chrono::steady_clock::now();
      for (std::int64_t k = 0; k < steps; ++k) sys->step();
      const double wall =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / static_cast<double>(steps);
      char row[512];
      std::snprintf(row, sizeof row, "%s,plain,1,%d,%lld,%lld,%.6g,%.6g,%.6g,0,0,0,0,1\n", kind.c_str(), threads,
                    static_cast<long long>(total), static_cast<long long>(steps), wall, wall, wall);
      std::fputs(row, stdout);
      if (!csv.empty()) std::ofstream(csv, std::ios::app) << row;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "bench_mpi: %s\n", e.what());
      rc = 1;
    }
    MPI_Finalize();
    return rc;
  }
  try {
    partix::DistributedSystem ds(scene_of(kind, total), MPI_COMM_WORLD);
    ds.step();  // a first step: the decomposition by measured work
    double worst = 0.0, compute = 0.0, mean = 0.0, comm = 0.0, migrate = 0.0, bytes = 0.0, max_bytes = 0.0,
           balance = 0.0;
    for (std::int64_t k = 0; k < steps; ++k) {
      MPI_Barrier(MPI_COMM_WORLD);
      const auto t0 = std::chrono::steady_clock::now();
      ds.step();
      double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      MPI_Allreduce(MPI_IN_PLACE, &wall, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
      const partix::DomainStats st = ds.stats();
      worst += wall, compute += st.max_compute_s, mean += st.mean_compute_s, comm += st.max_comm_s;
      migrate += st.migrate_s, bytes += st.exchange_bytes, max_bytes += st.max_rank_bytes;
      balance += st.work_balance;
    }
    const double k = static_cast<double>(steps);
    if (rank == 0) {
      char row[512];
      std::snprintf(row, sizeof row, "%s,%s,%d,%d,%lld,%lld,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.4f\n", kind.c_str(),
                    weak ? "weak" : "strong", ranks, threads, static_cast<long long>(total),
                    static_cast<long long>(steps), worst / k, compute / k, mean / k, comm / k, migrate / k, bytes / k,
                    max_bytes / k, balance / k);
      std::fputs(
          "scene,scaling,ranks,threads,N,steps,wall_s,max_force_s,mean_force_s,max_comm_s,migrate_s,bytes,"
          "max_rank_bytes,work_balance\n",
          stdout);
      std::fputs(row, stdout);
      if (!csv.empty()) {
        std::ofstream out(csv, std::ios::app);
        out << row;
        if (!out) throw std::runtime_error("cannot write " + csv);
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_mpi: [rank %d] %s\n", rank, e.what());
    rc = 1;
  }
  MPI_Finalize();
  return rc;
}
