// `mpirun -np P partix run SCENE`: the scene on every rank of
// MPI_COMM_WORLD (include/partix/mpi/distributed.hpp). Rank 0 owns the
// folder, the diagnostics and the progress line; every rank writes its
// file of each snapshot (GADGET's multi-file layout). Every decision that
// ends the run is taken by all ranks together, so none waits for another
// that has gone.
#include <mpi.h>

#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>

#include "../commands.hpp"
#include "../progress.hpp"
#include "../run_folder.hpp"
#include "partix/io/csv.hpp"
#include "partix/io/hdf5.hpp"
#include "partix/mpi/distributed.hpp"
#include "partix/partix_scene.hpp"

namespace partix::cli {
namespace {

int world_rank() {
  int r = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}

// The worst exit code over the ranks (0 when all succeeded).
int agree(int code) {
  int worst = 0;
  MPI_Allreduce(&code, &worst, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
  return worst;
}

// Runs f on every rank; a rank's error is printed by that rank (rank 0
// for errors every rank shares); returns the worst exit code of all.
template <class F>
int on_all(bool shared_error, F&& f) {
  int code = 0;
  try {
    f();
  } catch (const SceneError& e) {
    if (!shared_error || world_rank() == 0) std::fprintf(stderr, "error: %s\n", e.what());
    code = kExitScene;
  } catch (const NonFiniteError& e) {
    std::fprintf(stderr, "error: [rank %d] %s\n", world_rank(), e.what());
    code = kExitNonFinite;
  } catch (const std::exception& e) {
    if (!shared_error || world_rank() == 0) std::fprintf(stderr, "error: [rank %d] %s\n", world_rank(), e.what());
    code = kExitOutput;
  }
  return agree(code);
}

// What one rank-set run cannot do yet, refused before anything starts.
void check_options(const RunOptions& o, const SceneDesc& s) {
  if (o.resume)
    throw SceneError("partix resume under mpirun: checkpoints of a run on several ranks are not written yet");
  if (o.checkpoint_every > 0)
    throw SceneError("--checkpoint-every: a run on several MPI ranks writes no checkpoints yet; run without it");
  if (s.output.frames_every > 0)
    throw SceneError(
        "output.frames_every: frames are not drawn on several MPI ranks yet (render the snapshots "
        "afterwards: partix render)");
  if (s.accuracy.close_encounter > 0.0)
    throw SceneError("simulation.close_encounter: not watched on several MPI ranks yet; run on one rank");
}

// This rank's file of the snapshot at the current step.
void write_rank_snapshot(DistributedSystem& ds, const SceneDesc& scene, const std::string& dir) {
  System& sys = ds.local();
  const ParticleStore& s = sys.store();
  std::array<std::uint64_t, 6> mine{};
  for (std::size_t i = 0; i < s.size(); ++i) ++mine[s.has(Attr::Type) ? std::min<int>(s.flags(Attr::Type)[i], 5) : 1];
  SnapshotFiles part{.files = ds.ranks()};
  MPI_Allreduce(mine.data(), part.total.data(), 6, MPI_UINT64_T, MPI_SUM, MPI_COMM_WORLD);
  const std::string path = rank_snapshot_path(dir, sys.step_index(), ds.rank(), scene.output.format);
  if (scene.output.format == "csv")
    write_snapshot_csv(sys, path);
  else
    write_snapshot_hdf5(sys, path, scene.units, &part);
}

}  // namespace

int run_distributed(const RunOptions& o) {
  const int rank = world_rank();
  const bool root = rank == 0;
  SceneDesc scene;
  std::unique_ptr<oneapi::tbb::global_control> limit;
  std::unique_ptr<DistributedSystem> ds;
  // Every rank reads the scene and builds its part: the same errors on all.
  if (const int c = on_all(true, [&] {
        scene = parse_scene(read_scene_file(o.scene), o.scene, o.sets);
        apply_cli_overrides(o, scene);
        check_options(o, scene);
        limit = limit_threads(scene, o.quiet || !root);
        ds = std::make_unique<DistributedSystem>(scene, MPI_COMM_WORLD);
        check_start(o.scene, scene, ds->local());
      }))
    return c;
  const std::string dir = !o.out.empty() ? o.out : !scene.output.dir.empty() ? scene.output.dir : "out/" + scene.name;
  std::optional<FolderLock> lock;
  std::unique_ptr<DiagnosticsWriter> diag;
  if (const int c = on_all(false, [&] {
        if (!root) return;
        create_folder(dir);
        lock.emplace(dir);
        std::vector<std::string> inputs;
        for (const GeneratorDesc& g : scene.generators)
          if (const auto* f = g.get_if<FileGeneratorDesc>()) inputs.push_back(f->path);
        prepare_folder(dir, o.overwrite, 200.0 * static_cast<double>(placed_particles(scene)) + 1e6, inputs);
        if (scene.output.diagnostics_every > 0) diag = std::make_unique<DiagnosticsWriter>(dir + "/diagnostics.csv");
      }))
    return c;

  const std::int64_t diag_every = scene.output.diagnostics_every, snap_every = scene.output.snapshot_every;
  const double t_end = scene.t_end.value_or(std::numeric_limits<double>::infinity());
  std::int64_t last_row = -1, last_snapshot = -1;
  auto observe = [&](bool at_time, bool final) {
    const std::int64_t k = ds->local().step_index();
    if (diag_every > 0 && last_row != k && (k % diag_every == 0 || at_time || final)) {
      const Diagnostics d = ds->diagnostics();
      if (diag) diag->write(d);
      last_row = k;
    }
    if (last_snapshot != k && ((snap_every > 0 && k % snap_every == 0) || k == 0 || at_time || final)) {
      ds->local().ensure_accelerations();
      write_rank_snapshot(*ds, scene, dir);
      last_snapshot = k;
    }
  };
  if (const int c = on_all(false, [&] { observe(false, false); })) return c;
  const std::int64_t total = scene.steps;
  Progress progress(total, o.quiet || !root);
  if (scene.t_end) progress.set_time_goal(0.0, t_end);
  auto more = [&] { return scene.t_end ? ds->local().time() < t_end : ds->local().step_index() < total; };
  const int c = on_all(false, [&] {
    while (more()) {
      const double out = next_output_time(scene.output, ds->local().time());
      const double landing = std::min(out, t_end);
      ds->step_until(landing);
      progress.update(ds->local().step_index(), ds->local().time(), ds->size());
      observe(out <= t_end && ds->local().time() == landing, false);
    }
    observe(false, true);
    if (diag) diag->close();
  });
  progress.finish(ds->local().step_index(), ds->local().time(), ds->size());
  if (c != 0) {
    if (root)
      std::fprintf(stderr, "partix: stopped at step %lld on %d ranks; outputs up to the last good step are in %s\n",
                   static_cast<long long>(ds->local().step_index()), ds->ranks(), dir.c_str());
    return c;
  }
  const DomainStats st = ds->stats();
  if (root && !o.quiet)
    std::fprintf(stderr,
                 "%d MPI ranks: %llu particles (%llu to %llu a rank), work max / mean %.3f, %.3g MB exchanged in "
                 "the last step (at most %.3g MB by one rank), force time %.3g s on the slowest rank against %.3g s "
                 "on average\n",
                 st.ranks, static_cast<unsigned long long>(st.particles),
                 static_cast<unsigned long long>(st.min_particles), static_cast<unsigned long long>(st.max_particles),
                 st.work_balance, st.exchange_bytes / 1e6, st.max_rank_bytes / 1e6, st.max_compute_s,
                 st.mean_compute_s);
  return 0;
}

}  // namespace partix::cli
