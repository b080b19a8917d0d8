#pragma once
/// \file
/// Checkpoints: a run's whole state in one HDF5 file, so that a run stopped
/// and resumed gives the same bits as one that never stopped.
#include <cstdint>
#include <string>
#include <vector>

#include "partix/system.hpp"

namespace partix {

/// What resumes a run besides the system's state: the scene as it was run
/// (its text and path, so relative paths resolve, and the --set overrides),
/// the step or time the run was asked to reach, and the frames' field of view.
struct CheckpointRun {
  std::string scene_path{};
  std::string scene_text{};
  std::vector<std::string> sets{};
  std::int64_t steps = 0;
  double t_end = 0.0;                 ///< the time the run was asked to reach; 0: it runs to `steps`
  std::int64_t checkpoint_every = 0;  ///< the run's cadence, kept by a resume
  double frames_extent = 0.0;
  /// The energy guard's reference: the energy at the run's start and what
  /// its relative error divides by (0, 0: no guard).
  double energy0 = 0.0, energy_scale = 0.0;
};

/// Writes every allocated attribute of every particle (the spinning rows
/// too), the ids and the next id, and System::save_state() (clock, step,
/// integrator, emitters, neighbour structure, kernels' histories), with
/// run. Through a temporary name, fsynced and renamed. Throws OutputError.
void write_checkpoint(const System& sys, const CheckpointRun& run, const std::string& path);

/// The run a checkpoint belongs to (to rebuild its system). Throws
/// SceneError naming the file when it is not a partix checkpoint.
CheckpointRun read_checkpoint_run(const std::string& path);

/// Restores a checkpoint into sys, built from the checkpoint's own scene:
/// the store is replaced, then the state. Throws SceneError when the file
/// does not fit the system (other attributes, kernels or integrator).
void read_checkpoint(System& sys, const std::string& path);

}  // namespace partix
