#pragma once
// The partix program's commands. Each returns the process exit code:
// 0 success, 2 bad scene input, 3 non-finite state, 4 output failure.
#include <oneapi/tbb/global_control.h>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace partix {
struct SceneDesc;
struct OutputDesc;
struct CheckpointRun;
class System;
struct Diagnostics;
}  // namespace partix

namespace partix::cli {

inline constexpr int kExitScene = 2;
inline constexpr int kExitNonFinite = 3;
inline constexpr int kExitOutput = 4;
inline constexpr int kExitAccuracy = 5;  ///< the energy guard stopped the run

/// The energy guard's bound for a run of the scene (0: off): the scene's
/// simulation.max_energy_error, or 1% where it conserves energy, its method
/// is not implicit and it writes diagnostics.
double energy_bound(const SceneDesc& scene, const System& sys);

struct RunOptions {
  std::string scene;
  std::vector<std::string> sets;
  std::optional<std::int64_t> steps;
  std::optional<double> t_end;  ///< replaces the scene's steps or t_end (as --steps does)
  std::optional<double> dt;
  std::optional<int> threads;
  std::string out;
  bool profile = false;
  bool quiet = false;
  bool overwrite = false;             ///< replace another run's outputs in the folder
  std::int64_t checkpoint_every = 0;  ///< steps between checkpoints (0: only when stopped)
  bool checkpoint_every_given = false;
  bool resume = false;  ///< scene names a run's folder to resume
};

struct RenderCommand {
  std::string input;  ///< a snapshot, or with movie a run's folder
  std::string output;
  std::string view = "xy";
  std::string color = "density";
  int width = 1024;
  int height = 1024;
  double extent = 0.0;
  bool movie = false;
  int fps = 24;
  bool quiet = false;
};

/// `partix scale`: the scene at each thread count (strong scaling, or weak
/// with the generators' counts grown in proportion).
struct ScaleOptions {
  std::string scene;
  std::vector<std::string> sets;
  std::vector<int> threads;
  std::int64_t steps = 10;  ///< timed steps per thread count
  std::int64_t warmup = 2;  ///< untimed steps first (trees, caches, thread start-up)
  bool weak = false;
  std::string out;
  bool quiet = false;
};

int run(const RunOptions& o);
/// The command line's --steps, --t-end, --dt and --threads into the scene
/// (SceneError for a bad value).
void apply_cli_overrides(const RunOptions& o, SceneDesc& s);
/// The process's TBB threads: the scene's count, at most the cores (null: TBB's default).
std::unique_ptr<oneapi::tbb::global_control> limit_threads(SceneDesc& scene, bool quiet);
/// The first output time (output.times, output.interval) after t; infinity when none is left.
double next_output_time(const OutputDesc& o, double t);
/// What a checkpoint keeps of a fresh run: the scene's text and the overrides.
CheckpointRun checkpoint_run(const RunOptions& o, const SceneDesc& scene, const std::string& text);
/// The scene a checkpoint's run resumes with: its own text and overrides,
/// the command line's --steps, --t-end and --threads.
SceneDesc resumed_scene(const CheckpointRun& run, const RunOptions& o);
/// SceneError when the checkpointed state is at or past what the resume asks to reach.
void check_resume_point(const std::string& dir, const SceneDesc& scene, const System& sys);
/// Processes of the MPI job this program was started in (mpirun, srun);
/// 0 when it was not (or the build has no MPI).
int mpi_ranks();
/// MPI_Init when a launcher started the program (and the build has MPI),
/// MPI_Finalize at the end of main.
class MpiSession {
 public:
  MpiSession(int* argc, char*** argv);
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
};
/// `partix run` on every rank of MPI_COMM_WORLD (engine/cli/mpi).
int run_distributed(const RunOptions& o);
int scale(const ScaleOptions& o);
int render_command(const RenderCommand& c);
/// Bad input only the whole scene shows (no particles, a clock that
/// overflows, an initial state that is not finite): SceneError.
void check_start(const std::string& path, const SceneDesc& scene, const System& sys);
/// The first diagnostics column that is not finite, or "".
std::string nonfinite_column(const Diagnostics& d);
int validate(const std::string& scene, const std::vector<std::string>& sets);
int info(const std::string& scene, const std::vector<std::string>& sets);
int plugins(bool markdown);

}  // namespace partix::cli
