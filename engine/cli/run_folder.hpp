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

/// The files of an earlier run in dir, by name: diagnostics.csv,
/// counters.csv, profile.csv, snapshot_NNNNNN.{hdf5,csv}, frame_NNNNNN.png,
/// and the .tmp a killed run left of any of them. Other files are not
/// partix's and are never touched.
std::vector<std::string> previous_outputs(const std::string& dir);

/// Creates dir (and its parents). Throws OutputError.
void create_folder(const std::string& dir);

/// Refuses (OutputError) a folder holding another run's outputs unless
/// overwrite, which removes them (and only them) first; refuses to remove
/// a file the scene reads (inputs), a folder that cannot be written, or one
/// whose free space (counting what would be removed) is below need_bytes.
void prepare_folder(const std::string& dir, bool overwrite, double need_bytes, const std::vector<std::string>& inputs);

/// Before a resume from step `at`: removes the outputs a straight run would
/// not have at that point (diagnostics rows, snapshots and frames after
/// `at`, and the row and snapshot the stopped run added at `at` off its
/// cadence), so the folder continues as if the run had never stopped.
void trim_outputs(const std::string& dir, std::int64_t at, const SceneDesc& scene);

/// Writes the system's state in the scene's snapshot format.
void write_snapshot(const System& sys, const SceneDesc& scene, const std::string& dir);

}  // namespace partix::cli
