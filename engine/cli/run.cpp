#include <fcntl.h>
#include <oneapi/tbb/global_control.h>
#include <oneapi/tbb/info.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <new>

#include "commands.hpp"
#include "partix/partix_scene.hpp"
#include "partix/system/close_encounters.hpp"
#include "partix/system/energy_guard.hpp"
#include "partix/system/stability.hpp"
#include "progress.hpp"
#include "render_frame.hpp"
#include "run_folder.hpp"

namespace partix::cli {

// The energy bound a run checks: the scene's, or the default where the
// scene conserves energy, its method does not damp by design (an implicit
// method's numerical dissipation is its point) and it writes diagnostics
// (0: none).
double energy_bound(const SceneDesc& scene, const System& sys) {
  if (scene.output.diagnostics_every == 0) return 0.0;
  if (scene.accuracy.max_energy_error) return *scene.accuracy.max_energy_error;
  const IntegratorPlugin* p = registry().integrators.find(scene.system.integrator);
  if (p && p->family == IntegratorFamily::Implicit) return 0.0;
  return sys.conserves_energy() ? AccuracyDesc::kDefaultMaxEnergyError : 0.0;
}

namespace {

// What the first snapshot takes on disk (a margin for the rest): every
// attribute, the VTKHDF cell arrays, the headers.
double snapshot_bytes(const ParticleStore& s) {
  double per = 17.0 + (s.spin() ? 24.0 : 0.0);
  for (Attr a : s.attributes()) per += attr_info(a).bytes();
  return per * static_cast<double>(s.size()) + 1e6;
}

}  // namespace

// Validates the command-line overrides the way the loader validates keys.
void apply_cli_overrides(const RunOptions& o, SceneDesc& s) {
  if (o.steps) {
    if (*o.steps < 0) throw SceneError("--steps: expected an integer >= 0, got " + std::to_string(*o.steps));
    s.steps = *o.steps;
    s.t_end.reset();
  }
  if (o.t_end) {
    if (!(*o.t_end > 0.0) || !std::isfinite(*o.t_end)) throw SceneError("--t-end: expected a number > 0");
    s.t_end = *o.t_end;
  }
  if (o.dt) {
    if (!(*o.dt > 0.0) || !std::isfinite(*o.dt)) throw SceneError("--dt: expected a number > 0");
    s.system.dt = *o.dt;
  }
  if (o.threads) {
    if (*o.threads < 0) throw SceneError("--threads: expected an integer >= 0");
    s.system.threads = *o.threads;
  }
}

namespace {

void write_profile(const System& sys, const std::string& dir, bool print) {
  std::string text = "phase,calls,total_s\n";
  if (print) std::fprintf(stderr, "%-22s %10s %12s\n", "phase", "calls", "total_s");
  for (const auto& e : sys.profile().entries()) {
    char row[256];
    std::snprintf(row, sizeof row, "%s,%lld,%.9g\n", e.name.c_str(), static_cast<long long>(e.calls), e.total_s);
    text += row;
    if (print)
      std::fprintf(stderr, "%-22s %10lld %12.6f\n", e.name.c_str(), static_cast<long long>(e.calls), e.total_s);
  }
  write_file_whole(dir + "/profile.csv", text);
}

// The integrator's work: one line on stderr and counters.csv, so adaptive
// and implicit runs show what they cost (and how often a step was retried).
void write_counters(const System& sys, const std::string& dir, bool print) {
  const StepCounters c = sys.counters();
  char row[512];
  std::snprintf(row, sizeof row, "%s,%lld,%lld,%lld,%lld,%lld,%lld,%lld,%lld,%lld\n",
                std::string(sys.integrator().name()).c_str(), static_cast<long long>(c.accepted),
                static_cast<long long>(c.rejected), static_cast<long long>(c.evaluations),
                static_cast<long long>(c.jacobian_products), static_cast<long long>(c.newton_iterations),
                static_cast<long long>(c.cg_iterations), static_cast<long long>(c.cg_unconverged),
                static_cast<long long>(c.particle_evaluations), static_cast<long long>(c.substeps));
  write_file_whole(dir + "/counters.csv", std::string("integrator,accepted,rejected,evaluations,jacobian_products,"
                                                      "newton_iterations,cg_iterations,cg_unconverged,"
                                                      "particle_evaluations,substeps\n") +
                                              row);
  if (!print) return;
  std::fprintf(stderr, "%s: %lld steps accepted, %lld rejected, %lld derivative evaluations",
               std::string(sys.integrator().name()).c_str(), static_cast<long long>(c.accepted),
               static_cast<long long>(c.rejected), static_cast<long long>(c.evaluations));
  if (c.substeps > 0)
    std::fprintf(stderr, ", %lld sub-steps, %lld particle accelerations (%.3g a particle a step)",
                 static_cast<long long>(c.substeps), static_cast<long long>(c.particle_evaluations),
                 static_cast<double>(c.particle_evaluations) /
                     std::max(1.0, static_cast<double>(c.accepted) * static_cast<double>(sys.store().size())));
  if (c.newton_iterations > 0)
    std::fprintf(stderr, ", %lld Newton iterations, %lld CG iterations (%lld solves at the limit)",
                 static_cast<long long>(c.newton_iterations), static_cast<long long>(c.cg_iterations),
                 static_cast<long long>(c.cg_unconverged));
  std::fputs("\n", stderr);
}

// A state can be finite while its energy is not (|v| > 1e154 overflows
// v^2): stop with the diagnostic rather than write inf into the table.
void check_diagnostics(const System& s, const Diagnostics& d) {
  const std::string column = nonfinite_column(d);
  if (column.empty()) return;
  if (std::isfinite(d.kinetic) && std::isfinite(d.potential))
    throw NonFiniteError(s.step_index(), s.store().size() ? s.store().ids()[0] : 0, "diagnostic " + column);
  const ParticleStore& st = s.store();
  const double* v = st.vec(Attr::Velocity);
  const std::size_t n = st.size(), str = st.stride();
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(st.mass(i) * (v[i] * v[i] + v[str + i] * v[str + i] + v[2 * str + i] * v[2 * str + i])))
      throw NonFiniteError(s.step_index(), st.ids()[i], "kinetic energy");
  throw NonFiniteError(s.step_index(), n ? st.ids()[0] : 0, "potential energy");
}

// SIGINT and SIGTERM end the run between steps: the step in progress (and
// its outputs) completes, so no temporary file is left behind. The handler
// may run on any thread (a TBB worker), hence a lock-free atomic; a second
// signal gets the default action (a second Ctrl-C ends the process at once).
std::atomic<int> g_signal{0};
static_assert(std::atomic<int>::is_always_lock_free);
extern "C" void on_signal(int sig) {
  g_signal.store(sig, std::memory_order_relaxed);
  std::signal(sig, SIG_DFL);
}

}  // namespace

// More threads than cores only adds contention (and TBB's warnings): the
// results are the same bits for any count, so the program uses the cores.
std::unique_ptr<oneapi::tbb::global_control> limit_threads(SceneDesc& scene, bool quiet) {
  const int cores = oneapi::tbb::info::default_concurrency();
  if (scene.system.threads > cores) {
    if (!quiet)
      std::fprintf(stderr, "partix: %d threads asked for, %d cores here: using %d\n", scene.system.threads, cores,
                   cores);
    scene.system.threads = cores;
  }
  if (scene.system.threads <= 0) return nullptr;
  return std::make_unique<oneapi::tbb::global_control>(oneapi::tbb::global_control::max_allowed_parallelism,
                                                       static_cast<std::size_t>(scene.system.threads));
}

// The first output time (output.times, output.interval) after t; infinity
// when none is left. Interval times are k * interval, computed, never
// accumulated, so a resumed run finds the same ones.
double next_output_time(const OutputDesc& o, double t) {
  double next = std::numeric_limits<double>::infinity();
  const auto later = std::upper_bound(o.times.begin(), o.times.end(), t);
  if (later != o.times.end()) next = *later;
  if (o.interval > 0.0) {
    double k = std::floor(t / o.interval) + 1.0;
    while (k * o.interval <= t) k += 1.0;
    next = std::min(next, k * o.interval);
  }
  return next;
}

namespace {

// What the advisor says of the last good state under a failed run's
// error: most blow-ups are a step past the method's stability limit.
void print_stability_advice(System& sys) {
  try {
    const StabilityAdvice advice = advise_stability(sys);
    for (const std::string& line : advice.describe(sys.dt())) std::fprintf(stderr, "  stability: %s\n", line.c_str());
  } catch (const std::exception&) {
    // The advice is a courtesy: the error above stands on its own.
  }
}

// encounters.csv: one row per close encounter as it ends, flushed at once
// (a run that stops keeps every row of the encounters that had ended).
class EncounterLog {
 public:
  EncounterLog(const std::string& path, bool append)
      : fresh_(!append || !std::filesystem::exists(path) || std::filesystem::file_size(path) == 0),
        out_(path, fresh_ ? std::ios::trunc : std::ios::app) {
    if (!out_) throw OutputError("cannot write " + path);
    if (fresh_) out_ << "id_a,id_b,first_step,closest_step,last_step,closest_time,distance,speed,step_over_distance\n";
    out_.precision(17);
  }
  void write(const std::vector<Encounter>& es) {
    for (const Encounter& e : es)
      out_ << e.a << ',' << e.b << ',' << e.first_step << ',' << e.closest_step << ',' << e.last_step << ','
           << e.closest_time << ',' << e.distance << ',' << e.speed << ',' << e.step_over_distance << '\n';
    out_.flush();
  }

 private:
  bool fresh_;  // no rows yet (a new run, or a resumed one that had none): the header first
  std::ofstream out_;
};

// A run, fresh or resumed: the step loop with its outputs, checkpoints and
// signals. `resumed` says the folder already holds this run's outputs up to
// the system's current step.
int execute(const RunOptions& o, const SceneDesc& scene, System& sys_ref, const std::string& dir, bool resumed,
            CheckpointRun run) {
  System* sys = &sys_ref;
  sys->set_profiling(o.profile);
  const std::string checkpoint = dir + "/checkpoint.h5";
  auto diag = scene.output.diagnostics_every > 0
                  ? std::make_unique<DiagnosticsWriter>(dir + "/diagnostics.csv", resumed)
                  : nullptr;
  const std::int64_t diag_every = scene.output.diagnostics_every, snap_every = scene.output.snapshot_every;
  const std::int64_t frame_every = scene.output.frames_every, ckpt_every = o.checkpoint_every;
  const std::int64_t total = scene.steps;
  const double t_end = scene.t_end.value_or(std::numeric_limits<double>::infinity());
  // The time the step in progress lands on, and whether it is an output time.
  double landing = std::numeric_limits<double>::infinity();
  bool landing_is_output = false;
  std::int64_t last_snapshot = resumed ? sys->step_index() : -1, last_row = resumed ? sys->step_index() : -1;
  FrameRenderer frames(scene, run.frames_extent);
  // The accuracy guard, against the energy of the run's start (kept in
  // the checkpoint, so a resumed run still measures from there).
  std::optional<EnergyGuard> guard;
  double warned = 0.0;
  if (const double bound = energy_bound(scene, *sys); bound > 0.0 && diag) {
    if (resumed && run.energy_scale > 0.0)
      guard.emplace(*sys, bound, std::pair{run.energy0, run.energy_scale});
    else
      guard.emplace(*sys, bound);
    run.energy0 = guard->e0();
    run.energy_scale = guard->scale();
  }
  std::optional<CloseEncounters> encounters;
  std::optional<EncounterLog> encounter_log;
  if (scene.accuracy.close_encounter > 0.0) {
    encounters.emplace(scene.accuracy.close_encounter);
    encounter_log.emplace(dir + "/encounters.csv", resumed);
  }
  auto snapshot = [&](System& s) {
    s.ensure_accelerations();
    write_snapshot(s, scene, dir);
    last_snapshot = s.step_index();
  };
  auto save = [&](const System& s) {
    run.frames_extent = frames.extent();
    write_checkpoint(s, run, checkpoint);
  };
  sys->add_observer([&](System& s) {
    const std::int64_t k = s.step_index();
    const bool at_time = landing_is_output && s.time() == landing;
    if (diag && (k % diag_every == 0 || (!scene.t_end && k == total) || at_time)) {
      const Diagnostics d = s.diagnostics();
      check_diagnostics(s, d);
      diag->write(d);
      last_row = k;
      if (guard)
        if (auto r = guard->check(s, d)) {
          if (scene.accuracy.stop_on_energy_error) throw AccuracyError(std::move(*r));
          // Warn once, and again each time the error has grown tenfold.
          if (!(r->relative_error < 10.0 * warned)) {
            std::fprintf(stderr, "warning: %s\n", r->message().c_str());
            warned = r->relative_error;
          }
        }
    }
    if (encounters) encounter_log->write(encounters->observe(s));
    if ((snap_every > 0 && k % snap_every == 0) || k == 0 || at_time) snapshot(s);
    if (frame_every > 0 && k % frame_every == 0) frames.draw(s, frame_path(dir, k));
    if (ckpt_every > 0 && k % ckpt_every == 0 && k > 0) save(s);
  });
  // Before the first snapshot: a Ctrl-C while it is written waits for it.
  g_signal.store(0);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  if (!resumed) sys->observe_now();

  const std::int64_t first = sys->step_index();
  Progress progress(total - first, o.quiet);
  if (scene.t_end) progress.set_time_goal(sys->time(), t_end);
  auto more = [&] { return scene.t_end ? sys->time() < t_end : sys->step_index() < total; };
  bool stopped_by_guard = false;
  try {
    while (more() && g_signal.load(std::memory_order_relaxed) == 0) {
      const double out = next_output_time(scene.output, sys->time());
      landing = std::min(out, t_end);
      landing_is_output = out <= t_end;
      sys->step_until(landing);
      progress.update(sys->step_index() - first, sys->time(), sys->store().size());
    }
  } catch (const std::bad_alloc&) {
    progress.finish(sys->step_index() - first, sys->time(), sys->store().size());
    std::fprintf(stderr,
                 "error: out of memory at step %lld with %zu particles; outputs up to the last good step are "
                 "kept in %s\n",
                 static_cast<long long>(sys->step_index()), sys->store().size(), dir.c_str());
    return kExitOutput;
  } catch (const NonFiniteError& e) {
    progress.finish(sys->step_index() - first, sys->time(), sys->store().size());
    std::fprintf(stderr, "error: %s (dt = %g, integrator %s); outputs up to the last good step are kept in %s\n",
                 e.what(), sys->dt(), scene.system.integrator.c_str(), dir.c_str());
    print_stability_advice(*sys);
    return kExitNonFinite;
  } catch (const SolverError& e) {
    progress.finish(sys->step_index() - first, sys->time(), sys->store().size());
    std::fprintf(stderr, "error: %s; outputs up to the last good step are kept in %s\n", e.what(), dir.c_str());
    return kExitNonFinite;
  } catch (const AccuracyError& e) {
    // The state is finite and whole: it is written like a run's end (the
    // snapshot shows what went wrong), and the exit status says it failed.
    progress.finish(sys->step_index() - first, sys->time(), sys->store().size());
    std::fprintf(stderr, "error: %s; the run stops here (on_energy_error = \"warn\" goes on)\n", e.what());
    print_stability_advice(*sys);
    stopped_by_guard = true;
  }
  if (!stopped_by_guard) progress.finish(sys->step_index() - first, sys->time(), sys->store().size());
  if (encounters) {
    encounter_log->write(encounters->finish());
    if (encounters->count() > 0 && (!o.quiet || stopped_by_guard))
      std::fprintf(stderr, "close encounters: %zu pairs came within %s (encounters.csv); closest: %s\n",
                   encounters->count(), format_number(encounters->distance()).c_str(),
                   encounters->closest()->describe().c_str());
  }
  if (guard && !stopped_by_guard && !o.quiet && warned > 0.0)
    std::fprintf(stderr, "warning: the energy error passed simulation.max_energy_error = %s in this run\n",
                 format_number(guard->bound()).c_str());
  // The final state is always on disk, whatever the cadence (and after a
  // signal: the state the run stopped in).
  if (last_snapshot != sys->step_index()) snapshot(*sys);
  if (diag && last_row != sys->step_index()) diag->write(sys->diagnostics());
  if (diag) diag->close();
  const int sig = g_signal.load();
  // A stopped run, a run with checkpoints and a resumed one end with a
  // checkpoint (unless the cadence just wrote it), so each can go on.
  const bool final_checkpoint = sig != 0 || ckpt_every > 0 || resumed;
  if (final_checkpoint && !(ckpt_every > 0 && sys->step_index() % ckpt_every == 0 && sys->step_index() > 0)) save(*sys);
  if (o.profile) write_profile(*sys, dir, !o.quiet);
  write_counters(*sys, dir, !o.quiet);
  const std::vector<std::string> extra = write_kernel_outputs(*sys, dir);
  if (!extra.empty() && !o.quiet) {
    std::string list;
    for (const std::string& f : extra) list += (list.empty() ? "" : ", ") + f;
    std::fprintf(stderr, "kernel outputs: %s\n", list.c_str());
  }
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  if (sig != 0) {
    std::fprintf(stderr,
                 "partix: stopped by %s after step %lld (t = %s); the outputs of every step up to it are "
                 "complete in %s, with a checkpoint: partix resume %s\n",
                 sig == SIGINT ? "SIGINT" : "SIGTERM", static_cast<long long>(sys->step_index()),
                 format_number(sys->time()).c_str(), dir.c_str(), dir.c_str());
    return 128 + sig;
  }
  return stopped_by_guard ? kExitAccuracy : 0;
}

int run_scene(const RunOptions& o) {
  // Read once: the text is parsed here and kept in checkpoints.
  const std::string text = read_scene_file(o.scene);
  SceneDesc scene = parse_scene(text, o.scene, o.sets);
  apply_cli_overrides(o, scene);
  const auto limit = limit_threads(scene, o.quiet);
  std::unique_ptr<System> sys = build_system(scene);
  check_start(o.scene, scene, *sys);

  // Everything is validated: only now does anything touch the disk.
  const std::string dir = !o.out.empty() ? o.out : !scene.output.dir.empty() ? scene.output.dir : "out/" + scene.name;
  create_folder(dir);
  const FolderLock lock(dir);  // first: a live run's files are its own, not "another run's"
  std::vector<std::string> inputs;
  for (const GeneratorDesc& g : scene.generators)
    if (const auto* f = g.get_if<FileGeneratorDesc>()) inputs.push_back(f->path);
  prepare_folder(dir, o.overwrite, snapshot_bytes(sys->store()), inputs);
  return execute(o, scene, *sys, dir, false, checkpoint_run(o, scene, text));
}

}  // namespace

// The scene as run (its text and overrides), for a resume: --steps and
// --dt are overrides too.
CheckpointRun checkpoint_run(const RunOptions& o, const SceneDesc& scene, const std::string& text) {
  // Absolute: a resume from another folder still resolves the scene's files.
  CheckpointRun run{.scene_path = std::filesystem::absolute(o.scene).string(),
                    .scene_text = text,
                    .sets = o.sets,
                    .steps = scene.steps,
                    .t_end = scene.t_end.value_or(0.0),
                    .checkpoint_every = o.checkpoint_every};
  if (o.dt) run.sets.push_back("simulation.dt=" + format_number(*o.dt));
  return run;
}

SceneDesc resumed_scene(const CheckpointRun& run, const RunOptions& o) {
  SceneDesc scene = parse_scene(run.scene_text, run.scene_path, run.sets);
  scene.steps = o.steps ? *o.steps : run.steps;
  scene.t_end.reset();
  if (o.t_end)
    scene.t_end = *o.t_end;
  else if (!o.steps && run.t_end > 0.0)
    scene.t_end = run.t_end;
  if (o.threads) scene.system.threads = *o.threads;
  return scene;
}

void check_resume_point(const std::string& dir, const SceneDesc& scene, const System& sys) {
  if (scene.t_end && *scene.t_end <= sys.time())
    throw SceneError(dir + ": the checkpoint is at t = " + format_number(sys.time()) + ", at or past t_end " +
                     format_number(*scene.t_end) + " (give a larger --t-end to go on)");
  if (!scene.t_end && scene.steps <= sys.step_index())
    throw SceneError(dir + ": the checkpoint is at step " + std::to_string(sys.step_index()) + ", at or past --steps " +
                     std::to_string(scene.steps) + " (give a larger --steps to go on)");
}

namespace {

int resume_run(const RunOptions& o) {
  const std::string dir = o.scene;  // resume's argument is the run's folder
  const std::string checkpoint = dir + "/checkpoint.h5";
  std::error_code ec;
  if (!std::filesystem::is_regular_file(checkpoint, ec))
    throw SceneError(dir +
                     ": no checkpoint.h5 (a run writes one with --checkpoint-every N, and when a signal "
                     "stops it)");
  // The folder is ours before its checkpoint is read: no other run can
  // replace it underneath.
  const FolderLock lock(dir);
  CheckpointRun run = read_checkpoint_run(checkpoint);
  SceneDesc scene = resumed_scene(run, o);
  const auto limit = limit_threads(scene, o.quiet);
  std::unique_ptr<System> sys = build_system(scene);
  read_checkpoint(*sys, checkpoint);
  const std::int64_t at = sys->step_index();
  check_resume_point(dir, scene, *sys);
  run.steps = scene.steps;
  run.t_end = scene.t_end.value_or(0.0);
  RunOptions ro = o;
  if (o.checkpoint_every_given)
    run.checkpoint_every = o.checkpoint_every;
  else
    ro.checkpoint_every = run.checkpoint_every;  // the run's own cadence goes on
  trim_outputs(dir, at, scene);
  return execute(ro, scene, *sys, dir, true, run);
}
}  // namespace

int run(const RunOptions& o) {
  try {
    return o.resume ? resume_run(o) : run_scene(o);
  } catch (const SceneError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return kExitScene;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return kExitOutput;
  }
}

int validate(const std::string& scene, const std::vector<std::string>& sets) {
  // Every error of the file at once (a run stops at the first).
  const std::vector<std::string> errors = scene_file_errors(scene, sets);
  if (!errors.empty()) {
    for (const std::string& e : errors) std::fprintf(stderr, "error: %s\n", e.c_str());
    if (errors.size() > 1) std::fprintf(stderr, "%s: %zu errors\n", scene.c_str(), errors.size());
    return kExitScene;
  }
  try {
    const SceneDesc s = load_scene(scene, sets);
    check_start(scene, s, *build_system(s));
    std::printf("%s: valid\n", scene.c_str());
    return 0;
  } catch (const SceneError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return kExitScene;
  }
}

}  // namespace partix::cli
