#pragma once
// A run's output folder: what a run writes there, and the checks made before
// the first byte is written.
#include <cstdint>
#include <string>
#include <vector>

namespace partix {
class System;
struct SceneDesc;
}  // namespace partix

namespace partix::cli {

/// DIR/snapshot_NNNNNN.hdf5 (or .csv), DIR/frame_NNNNNN.png.
std::string snapshot_path(const std::string& dir, std::int64_t step, const std::string& format);
std::string frame_path(const std::string& dir, std::int64_t step);

/// The files of an earlier run in dir (diagnostics, counters, profile,
/// snapshots, frames, checkpoints), by name; other files are not partix's.
std::vector<std::string> previous_outputs(const std::string& dir);

/// Creates dir (and its parents). Throws OutputError.
void create_folder(const std::string& dir);

/// Refuses (OutputError) a folder holding another run's
/// outputs unless overwrite, which removes them first; refuses a folder
/// that cannot be written, or whose free space is below need_bytes.
void prepare_folder(const std::string& dir, bool overwrite, double need_bytes);

/// Writes the system's state in the scene's snapshot format.
void write_snapshot(const System& sys, const SceneDesc& scene, const std::string& dir);

}  // namespace partix::cli
