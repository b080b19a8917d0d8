#include "run_folder.hpp"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <system_error>

#include "partix/core/error.hpp"
#include "partix/io/csv.hpp"
#include "partix/io/hdf5.hpp"
#include "partix/scene/scene_desc.hpp"

namespace partix::cli {
namespace fs = std::filesystem;

namespace {

std::string numbered(const std::string& dir, const char* stem, std::int64_t step, const std::string& ext) {
  char name[64];
  std::snprintf(name, sizeof name, "%s_%06lld.%s", stem, static_cast<long long>(step), ext.c_str());
  return dir + "/" + name;
}

// Exactly the names a run writes, so a user's snapshot_notes.csv is safe
// (snapshot_NNNNNN.K.hdf5, checkpoint.K.h5: rank K's file of an MPI run).
bool is_output(const std::string& name) {
  static const std::regex outputs(
      R"(((diagnostics|counters|profile|encounters)\.csv|snapshot_[0-9]{6,}(\.[0-9]+)?\.(csv|hdf5)|frame_[0-9]{6,}\.png|checkpoint(\.[0-9]+\.h5(\.next)?|\.h5|\.next))(\.tmp)?)");
  return std::regex_match(name, outputs);
}

}  // namespace

std::string snapshot_path(const std::string& dir, std::int64_t step, const std::string& format) {
  return numbered(dir, "snapshot", step, format);
}

std::string frame_path(const std::string& dir, std::int64_t step) { return numbered(dir, "frame", step, "png"); }

std::string rank_snapshot_path(const std::string& dir, std::int64_t step, int rank, const std::string& format) {
  return numbered(dir, "snapshot", step, std::to_string(rank) + "." + format);
}

std::vector<std::string> previous_outputs(const std::string& dir) {
  std::vector<std::string> found;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    // A run's outputs are regular files (a link to a device is not one).
    const std::string name = e.path().filename().string();
    if (e.is_regular_file(ec) && is_output(name)) found.push_back(name);
  }
  std::sort(found.begin(), found.end());
  return found;
}

void create_folder(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw OutputError(dir + ": cannot create the output folder (" + ec.message() + ")");
  if (!fs::is_directory(dir)) throw OutputError(dir + ": exists and is not a folder");
}

void prepare_folder(const std::string& dir, bool overwrite, double need_bytes, const std::vector<std::string>& inputs) {
  std::error_code ec;
  const std::vector<std::string> old = previous_outputs(dir);
  if (!old.empty() && !overwrite)
    throw OutputError(dir + " holds another run's outputs (" + old.front() +
                      (old.size() > 1 ? " and " + std::to_string(old.size() - 1) + " more" : std::string()) +
                      "): pass --overwrite to replace them, or choose another --out");
  double freed = 0.0;
  for (const std::string& name : old) {
    const std::string p = dir + "/" + name;
    for (const std::string& in : inputs)
      if (fs::equivalent(p, in, ec))
        throw OutputError(p + " is an input of this scene: --overwrite would delete it; copy it out of " + dir +
                          " or choose another --out");
    freed += static_cast<double>(fs::file_size(p, ec));
  }
  // Checked before anything is removed: a refused run leaves the old one.
  const fs::space_info space = fs::space(dir, ec);
  if (!ec && static_cast<double>(space.available) + freed < need_bytes)
    throw OutputError(dir + ": " + std::to_string(space.available / 1000000) +
                      " MB free, the run's first outputs need " +
                      std::to_string(static_cast<long long>(need_bytes / 1e6)) + " MB");
  // Written and removed: a read-only folder shows now, not at the first row.
  const std::string probe = dir + "/.partix.probe";
  std::FILE* f = std::fopen(probe.c_str(), "w");
  const bool writable = f && std::fputs("partix\n", f) >= 0;
  if (f && std::fclose(f) != 0) f = nullptr;
  std::remove(probe.c_str());
  if (!writable || !f) throw OutputError(dir + ": the output folder is not writable");
  for (const std::string& name : old) {
    fs::remove(dir + "/" + name, ec);
    if (ec) throw OutputError(dir + "/" + name + ": cannot remove (" + ec.message() + ")");
  }
}

void trim_outputs(const std::string& dir, std::int64_t at, const SceneDesc& scene) {
  std::error_code ec;
  const std::int64_t snap_every = scene.output.snapshot_every, diag_every = scene.output.diagnostics_every;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    std::smatch m;
    // snapshot_NNNNNN.K.hdf5: file K of an MPI run's snapshot.
    static const std::regex numbered(R"((snapshot|frame)_([0-9]{6,})(\.[0-9]+)?\.(csv|hdf5|png)(\.tmp)?)");
    if (!std::regex_match(name, m, numbered)) continue;
    const std::int64_t k = std::stoll(m[2].str());
    const bool on_cadence = k == 0 || (m[1] == "snapshot" ? snap_every > 0 && k % snap_every == 0 : true);
    if (k > at || m[5].matched || (k == at && !on_cadence)) fs::remove(e.path(), ec);
  }
  const std::string diag = dir + "/diagnostics.csv";
  if (diag_every <= 0 || !fs::exists(diag, ec)) return;
  std::ifstream in(diag);
  std::string line, kept;
  std::size_t commas = 0;
  bool header = true;
  while (std::getline(in, line)) {
    if (header) {
      commas = static_cast<std::size_t>(std::count(line.begin(), line.end(), ','));
    } else {
      // A row cut short by a kill or a full disk is dropped, as is every
      // row a straight run would not have at this point.
      std::int64_t k = -1;
      const auto [p, err] = std::from_chars(line.data(), line.data() + line.size(), k);
      const bool whole = err == std::errc() && *p == ',' &&
                         static_cast<std::size_t>(std::count(line.begin(), line.end(), ',')) == commas;
      if (!whole || k > at || (k == at && k % diag_every != 0 && k != 0)) continue;
    }
    header = false;
    kept += line + '\n';
  }
  write_file_whole(diag, kept);
}

void write_snapshot(const System& sys, const SceneDesc& scene, const std::string& dir) {
  const std::string path = snapshot_path(dir, sys.step_index(), scene.output.format);
  if (scene.output.format == "csv")
    write_snapshot_csv(sys, path);
  else
    write_snapshot_hdf5(sys, path, scene.units);
}

}  // namespace partix::cli
