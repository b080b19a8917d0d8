#pragma once
// A run's output folder: what a run writes there, and the checks made before
// the first byte is written.
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include "partix/core/error.hpp"

namespace partix {
class System;
struct SceneDesc;
}  // namespace partix

namespace partix::cli {

/// DIR/snapshot_NNNNNN.hdf5 (or .csv), DIR/frame_NNNNNN.png.
std::string snapshot_path(const std::string& dir, std::int64_t step, const std::string& format);
std::string frame_path(const std::string& dir, std::int64_t step);
/// File `rank` of an MPI run's snapshot: DIR/snapshot_NNNNNN.RANK.FORMAT
/// (GADGET's multi-file names).
std::string rank_snapshot_path(const std::string& dir, std::int64_t step, int rank, const std::string& format);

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

// One run per output folder: a second run into the same folder would
// interleave diagnostics rows and race on snapshot renames. The lock is
// flock on DIR/.partix.lock, held until the process ends; the file keeps the
// holder's pid for the message. The file itself stays: deleting it on exit
// would let a run that opened the old file and a run that created a new one
// both hold "the" lock.
class FolderLock {
 public:
  explicit FolderLock(const std::string& dir) : path_(dir + "/.partix.lock") {
    fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw OutputError(path_ + ": cannot create the output folder's lock");
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      std::ifstream in(path_);
      long pid = 0;
      in >> pid;
      release();
      throw OutputError(dir + ": in use by another partix run (pid " + std::to_string(pid) +
                        "); wait for it or choose another --out");
    }
    const std::string pid = std::to_string(::getpid()) + "\n";
    if (::ftruncate(fd_, 0) != 0 || ::write(fd_, pid.data(), pid.size()) != static_cast<ssize_t>(pid.size())) {
      release();
      throw OutputError(path_ + ": write failed");
    }
  }
  ~FolderLock() { release(); }
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

 private:
  void release() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }
  std::string path_;
  int fd_ = -1;
};

}  // namespace partix::cli
