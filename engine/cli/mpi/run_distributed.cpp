// `mpirun -np P partix run SCENE`: the scene on every rank of
// MPI_COMM_WORLD (include/partix/mpi/distributed.hpp). Rank 0 owns the
// folder, the diagnostics and the progress line; every rank writes its
// file of each snapshot (GADGET's multi-file layout). Every decision that
// ends the run is taken by all ranks together, so none waits for another
// that has gone.
#include <mpi.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>

#include "../commands.hpp"
#include "../progress.hpp"
#include "../run_folder.hpp"
#include "partix/io/checkpoint.hpp"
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

// Every rank's error at rank 0, which prints each distinct one once, with
// the ranks it came from unless all had it.
void report(const std::string& message) {
  int ranks = 1, len = static_cast<int>(message.size());
  MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  std::vector<int> lens(static_cast<std::size_t>(ranks)), displ(lens.size());
  MPI_Gather(&len, 1, MPI_INT, lens.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
  int total = 0;
  for (std::size_t r = 0; r < lens.size(); ++r) displ[r] = total, total += lens[r];
  std::string all(static_cast<std::size_t>(world_rank() == 0 ? total : 0), '\0');
  MPI_Gatherv(message.data(), len, MPI_CHAR, all.data(), lens.data(), displ.data(), MPI_CHAR, 0, MPI_COMM_WORLD);
  if (world_rank() != 0) return;
  std::vector<std::pair<std::string, std::string>> distinct;  // message, its ranks
  int with = 0;
  for (std::size_t r = 0; r < lens.size(); ++r) {
    if (lens[r] == 0) continue;
    ++with;
    std::string m = all.substr(static_cast<std::size_t>(displ[r]), static_cast<std::size_t>(lens[r]));
    auto it = std::find_if(distinct.begin(), distinct.end(), [&](const auto& d) { return d.first == m; });
    if (it == distinct.end()) it = distinct.insert(distinct.end(), {std::move(m), std::string()});
    it->second += (it->second.empty() ? "" : ", ") + std::to_string(r);
  }
  for (const auto& [m, from] : distinct)
    if (distinct.size() == 1 && with == ranks)
      std::fprintf(stderr, "error: %s\n", m.c_str());
    else
      std::fprintf(stderr, "error: [rank %s] %s\n", from.c_str(), m.c_str());
}

// Runs f on every rank, then every rank learns the worst exit code and
// rank 0 prints what failed where. Each call is one agreement point: f
// must not leave a collective half-entered (System steps vote before they
// commit, StepVetoed on the ranks that did not fail).
template <class F>
int on_all(F&& f) {
  int code = 0;
  std::string message;
  try {
    f();
  } catch (const StepVetoed&) {
    code = 0;  // the failing rank says why, and its code is the worst
  } catch (const SceneError& e) {
    code = kExitScene, message = e.what();
  } catch (const NonFiniteError& e) {
    code = kExitNonFinite, message = e.what();
  } catch (const SolverError& e) {
    code = kExitNonFinite, message = e.what();
  } catch (const std::bad_alloc&) {
    code = kExitOutput, message = "out of memory";
  } catch (const std::exception& e) {
    code = kExitOutput, message = e.what();
  }
  report(message);
  int worst = 0;
  MPI_Allreduce(&code, &worst, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
  return worst;
}

// What one rank-set run cannot do yet, refused before anything starts.
void check_options(const SceneDesc& s) {
  if (s.output.frames_every > 0)
    throw SceneError(
        "output.frames_every: frames are not drawn on several MPI ranks yet (render the snapshots "
        "afterwards: partix render)");
  if (s.accuracy.close_encounter > 0.0)
    throw SceneError("simulation.close_encounter: not watched on several MPI ranks yet; run on one rank");
}

std::string checkpoint_path(const std::string& dir, int rank) {
  return dir + "/checkpoint." + std::to_string(rank) + ".h5";
}

// Rank 0 writes it once every rank's checkpoint.K.h5.next is whole, and
// removes it once every rank has renamed its file.
std::string commit_mark(const std::string& dir) { return dir + "/checkpoint.next"; }

void rename_whole(const std::string& from, const std::string& to) {
  std::error_code ec;
  std::filesystem::rename(from, to, ec);
  if (ec) throw OutputError(to + ": cannot rename " + from + " (" + ec.message() + ")");
}

// SIGINT and SIGTERM (mpirun forwards them to every rank) end the run
// between steps, once every rank has seen one: the ranks agree each step.
std::atomic<int> g_signal{0};
static_assert(std::atomic<int>::is_always_lock_free);
extern "C" void on_rank_signal(int sig) {
  g_signal.store(sig, std::memory_order_relaxed);
  std::signal(sig, SIG_DFL);
}

int agreed_signal() {
  int mine = g_signal.load(std::memory_order_relaxed), sig = 0;
  MPI_Allreduce(&mine, &sig, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
  return sig;
}

// The snapshot's totals over the ranks (GADGET's NumPart_Total).
SnapshotFiles snapshot_files(DistributedSystem& ds) {
  const ParticleStore& s = ds.local().store();
  std::array<std::uint64_t, 6> mine{};
  for (std::size_t i = 0; i < s.size(); ++i) ++mine[s.has(Attr::Type) ? std::min<int>(s.flags(Attr::Type)[i], 5) : 1];
  SnapshotFiles part{.files = ds.ranks()};
  MPI_Allreduce(mine.data(), part.total.data(), 6, MPI_UINT64_T, MPI_SUM, MPI_COMM_WORLD);
  return part;
}

// This rank's file of the snapshot at the current step.
void write_rank_snapshot(DistributedSystem& ds, const SceneDesc& scene, const std::string& dir,
                         const SnapshotFiles& part) {
  System& sys = ds.local();
  const std::string path = rank_snapshot_path(dir, sys.step_index(), ds.rank(), scene.output.format);
  if (scene.output.format == "csv")
    write_snapshot_csv(sys, path);
  else
    write_snapshot_hdf5(sys, path, scene.units, &part);
}

}  // namespace

int run_distributed(const RunOptions& o) {
  const bool root = world_rank() == 0;
  int ranks = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  SceneDesc scene;
  CheckpointRun run;
  std::unique_ptr<oneapi::tbb::global_control> limit;
  // A resume's argument is the run's folder, holding checkpoint.K.h5 of
  // each rank K (written on this many ranks: the domains are the ranks').
  const std::string ckpt = o.resume ? checkpoint_path(o.scene, world_rank()) : std::string();
  if (o.resume) {
    // A run stopped in its last checkpoint: with the commit mark, every
    // rank's .next was whole and the renames had begun (they are finished
    // here); without it the set was cut short, and the last whole one stands.
    std::error_code ec;
    const bool committed = std::filesystem::exists(commit_mark(o.scene), ec);
    if (const int c = on_all([&] {
          if (!std::filesystem::is_regular_file(ckpt + ".next", ec)) return;
          if (committed)
            rename_whole(ckpt + ".next", ckpt);
          else
            std::filesystem::remove(ckpt + ".next", ec);
        }))
      return c;
    if (const int c = on_all([&] {
          if (world_rank() == 0 && committed) std::filesystem::remove(commit_mark(o.scene), ec);
        }))
      return c;
  }
  // Every rank reads the scene (the same errors on all), then builds its part.
  if (const int c = on_all([&] {
        if (o.resume) {
          std::error_code ec;
          if (!std::filesystem::is_regular_file(ckpt, ec))
            throw SceneError(o.scene + ": no " + std::filesystem::path(ckpt).filename().string() + " (a run on " +
                             std::to_string(ranks) +
                             " MPI ranks writes one a rank with --checkpoint-every N; resume on as many ranks as "
                             "wrote them)");
          if (std::filesystem::exists(checkpoint_path(o.scene, ranks), ec))
            throw SceneError(o.scene + ": the checkpoints were written by more than " + std::to_string(ranks) +
                             " MPI ranks; resume on as many ranks as wrote them");
          run = read_checkpoint_run(ckpt);
          scene = resumed_scene(run, o);
        } else {
          const std::string text = read_scene_file(o.scene);
          scene = parse_scene(text, o.scene, o.sets);
          apply_cli_overrides(o, scene);
          run = checkpoint_run(o, scene, text);
        }
        check_options(scene);
        limit = limit_threads(scene, o.quiet || !root);
      }))
    return c;
  std::unique_ptr<DistributedSystem> ds;
  if (const int c = on_all([&] { ds = std::make_unique<DistributedSystem>(scene, MPI_COMM_WORLD); })) return c;
  const std::string dir = o.resume                    ? o.scene
                          : !o.out.empty()            ? o.out
                          : !scene.output.dir.empty() ? scene.output.dir
                                                      : "out/" + scene.name;
  std::int64_t at = 0;
  if (o.resume) {
    // Each rank takes back its own particles and state; the files must be
    // of one step (a set cut short by a failure is refused).
    if (const int c = on_all([&] { read_checkpoint(ds->local(), ckpt); })) return c;
    at = ds->local().step_index();
    std::vector<std::int64_t> steps(static_cast<std::size_t>(ranks));
    MPI_Allgather(&at, 1, MPI_INT64_T, steps.data(), 1, MPI_INT64_T, MPI_COMM_WORLD);
    if (const int c = on_all([&] {
          for (const std::int64_t s : steps)
            if (s != at)
              throw SceneError(dir + ": the ranks' checkpoints are of different steps (" + std::to_string(steps[0]) +
                               " and " + std::to_string(s) + "): the last checkpoint was cut short");
          check_resume_point(dir, scene, ds->local());
        }))
      return c;
    run.steps = scene.steps;
    run.t_end = scene.t_end.value_or(0.0);
    if (o.checkpoint_every_given) run.checkpoint_every = o.checkpoint_every;
  } else if (const int c = on_all([&] { check_start(o.scene, scene, ds->local()); })) {
    return c;
  }
  const std::int64_t ckpt_every = run.checkpoint_every;
  std::optional<FolderLock> lock;
  std::unique_ptr<DiagnosticsWriter> diag;
  if (const int c = on_all([&] {
        if (!root) return;
        if (!o.resume) create_folder(dir);
        lock.emplace(dir);
        if (o.resume) {
          trim_outputs(dir, at, scene);
        } else {
          std::vector<std::string> inputs;
          for (const GeneratorDesc& g : scene.generators)
            if (const auto* f = g.get_if<FileGeneratorDesc>()) inputs.push_back(f->path);
          prepare_folder(dir, o.overwrite, 200.0 * static_cast<double>(placed_particles(scene)) + 1e6, inputs);
        }
        if (scene.output.diagnostics_every > 0)
          diag = std::make_unique<DiagnosticsWriter>(dir + "/diagnostics.csv", o.resume);
      }))
    return c;

  const std::int64_t diag_every = scene.output.diagnostics_every, snap_every = scene.output.snapshot_every;
  const double t_end = scene.t_end.value_or(std::numeric_limits<double>::infinity());
  // The accuracy guard on the whole system's energy: every rank holds the
  // same diagnostics, so every rank takes the same decision.
  const double bound = energy_bound(scene, ds->local());
  double e0 = run.energy0, scale = run.energy_scale > 0.0 ? run.energy_scale : 1.0, warned = 0.0;
  bool stopped = false;
  std::int64_t last_row = o.resume ? at : -1, last_snapshot = o.resume ? at : -1, last_checkpoint = o.resume ? at : -1;
  // Every rank's file of one checkpoint, in two phases: each writes
  // checkpoint.K.h5.next, and only once all have does each rename its own,
  // so a failure while writing leaves the last set whole, and one between
  // the renames leaves complete .next files that a resume takes.
  auto save = [&]() -> int {
    run.energy0 = e0, run.energy_scale = scale;
    const std::string path = checkpoint_path(dir, ds->rank());
    if (const int c = on_all([&] { write_checkpoint(ds->local(), run, path + ".next"); })) return c;
    if (const int c = on_all([&] {
          if (root) write_file_whole(commit_mark(dir), std::to_string(ds->local().step_index()) + "\n");
        }))
      return c;
    if (const int c = on_all([&] { rename_whole(path + ".next", path); })) return c;
    if (const int c = on_all([&] {
          std::error_code ec;
          if (root) std::filesystem::remove(commit_mark(dir), ec);
        }))
      return c;
    last_checkpoint = ds->local().step_index();
    return 0;
  };
  // One output time: the diagnostics row (collective, then rank 0 writes),
  // then each rank's snapshot file, each agreed.
  auto observe = [&](bool at_time, bool final) -> int {
    const std::int64_t k = ds->local().step_index();
    if (diag_every > 0 && last_row != k && (k % diag_every == 0 || at_time || final)) {
      Diagnostics d;
      if (const int c = on_all([&] { d = ds->diagnostics(); })) return c;
      if (const int c = on_all([&] {
            if (diag) diag->write(d);
          }))
        return c;
      last_row = k;
      if (k == 0 && !o.resume) {
        e0 = d.energy();
        scale = e0 != 0.0 ? std::abs(e0) : d.kinetic + std::abs(d.potential);
        if (!(scale > 0.0)) scale = 1.0;
      } else if (bound > 0.0) {
        const double err = std::abs(d.energy() - e0) / scale;
        if (err > bound && !(err < 10.0 * warned)) {
          if (root)
            std::fprintf(
                stderr,
                "%s: the energy error |E - E0| / |E0| = %s at step %lld passed "
                "simulation.max_energy_error = %s%s\n",
                scene.accuracy.stop_on_energy_error ? "error" : "warning", format_number(err).c_str(),
                static_cast<long long>(k), format_number(bound).c_str(),
                scene.accuracy.stop_on_energy_error ? "; the run stops here (on_energy_error = \"warn\" goes on)" : "");
          warned = err;
          stopped = scene.accuracy.stop_on_energy_error;
        }
      }
    }
    if (last_snapshot != k && ((snap_every > 0 && k % snap_every == 0) || k == 0 || at_time || final || stopped)) {
      if (const int c = on_all([&] { ds->local().ensure_accelerations(); })) return c;
      SnapshotFiles part;
      if (const int c = on_all([&] { part = snapshot_files(*ds); })) return c;
      if (const int c = on_all([&] { write_rank_snapshot(*ds, scene, dir, part); })) return c;
      last_snapshot = k;
    }
    if (ckpt_every > 0 && k % ckpt_every == 0 && k > 0 && last_checkpoint != k)
      if (const int c = save()) return c;
    return 0;
  };
  g_signal.store(0);
  std::signal(SIGINT, on_rank_signal);
  std::signal(SIGTERM, on_rank_signal);
  if (!o.resume)
    if (const int c = observe(false, false)) return c;
  const std::int64_t total = scene.steps;
  Progress progress(total, o.quiet || !root);
  if (scene.t_end) progress.set_time_goal(ds->local().time(), t_end);
  auto more = [&] { return scene.t_end ? ds->local().time() < t_end : ds->local().step_index() < total; };
  int c = 0;
  int sig = 0;
  while (c == 0 && !stopped && more()) {
    sig = agreed_signal();
    if (sig != 0) break;
    const double out = next_output_time(scene.output, ds->local().time());
    const double landing = std::min(out, t_end);
    c = on_all([&] { ds->step_until(landing); });
    if (c != 0) break;
    progress.update(ds->local().step_index(), ds->local().time(), ds->size());
    c = observe(out <= t_end && ds->local().time() == landing, false);
  }
  if (c == 0 && sig == 0) sig = agreed_signal();  // one that came during the last step
  progress.finish(ds->local().step_index(), ds->local().time(), ds->size());
  if (c == 0) {
    // A stopped run, a run with checkpoints and a resumed one end with a
    // checkpoint (unless the cadence just wrote it), so each can go on;
    // before the final outputs, whose evaluations are not the straight run's.
    if ((sig != 0 || ckpt_every > 0 || o.resume) && last_checkpoint != ds->local().step_index()) c = save();
    // The final state is always on disk, whatever the cadence.
    if (c == 0) c = observe(false, true);
  }
  if (const int cl = on_all([&] {
        if (diag) diag->close();
      });
      cl != 0 && c == 0)
    c = cl;
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  if (sig != 0 && c == 0) {
    if (root)
      std::fprintf(stderr,
                   "partix: stopped by %s after step %lld on %d ranks; the outputs of every step up to it are "
                   "complete in %s, with a checkpoint: mpirun -np %d partix resume %s\n",
                   sig == SIGINT ? "SIGINT" : "SIGTERM", static_cast<long long>(ds->local().step_index()), ranks,
                   dir.c_str(), ranks, dir.c_str());
    return 128 + sig;
  }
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
                 "on average, %.3g s in MPI calls\n",
                 st.ranks, static_cast<unsigned long long>(st.particles),
                 static_cast<unsigned long long>(st.min_particles), static_cast<unsigned long long>(st.max_particles),
                 st.work_balance, st.exchange_bytes / 1e6, st.max_rank_bytes / 1e6, st.max_compute_s, st.mean_compute_s,
                 st.max_comm_s);
  return stopped ? kExitAccuracy : 0;
}

}  // namespace partix::cli
