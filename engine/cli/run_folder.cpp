#include "run_folder.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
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

bool starts_with(const std::string& s, const char* p) { return s.rfind(p, 0) == 0; }
bool ends_with(const std::string& s, const std::string& e) {
  return s.size() >= e.size() && s.compare(s.size() - e.size(), e.size(), e) == 0;
}

bool is_output(const std::string& name) {
  if (name == "diagnostics.csv" || name == "counters.csv" || name == "profile.csv") return true;
  if (starts_with(name, "snapshot_") && (ends_with(name, ".csv") || ends_with(name, ".hdf5"))) return true;
  if (starts_with(name, "frame_") && ends_with(name, ".png")) return true;
  return starts_with(name, "checkpoint");
}

}  // namespace

std::string snapshot_path(const std::string& dir, std::int64_t step, const std::string& format) {
  return numbered(dir, "snapshot", step, format);
}

std::string frame_path(const std::string& dir, std::int64_t step) { return numbered(dir, "frame", step, "png"); }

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

void prepare_folder(const std::string& dir, bool overwrite, double need_bytes) {
  std::error_code ec;
  const std::vector<std::string> old = previous_outputs(dir);
  if (!old.empty() && !overwrite)
    throw OutputError(dir + " holds another run's outputs (" + old.front() +
                      (old.size() > 1 ? " and " + std::to_string(old.size() - 1) + " more" : std::string()) +
                      "): pass --overwrite to replace them, or choose another --out");
  for (const std::string& name : old) {
    fs::remove(dir + "/" + name, ec);
    if (ec) throw OutputError(dir + "/" + name + ": cannot remove (" + ec.message() + ")");
  }
  // Written and removed: a read-only folder shows now, not at the first row.
  const std::string probe = dir + "/.partix.probe";
  std::FILE* f = std::fopen(probe.c_str(), "w");
  if (!f || std::fputs("partix\n", f) < 0 || std::fclose(f) != 0)
    throw OutputError(dir + ": the output folder is not writable");
  std::remove(probe.c_str());
  const fs::space_info space = fs::space(dir, ec);
  if (!ec && static_cast<double>(space.available) < need_bytes)
    throw OutputError(dir + ": " + std::to_string(space.available / 1000000) + " MB free, the run's first outputs need " +
                      std::to_string(static_cast<long long>(need_bytes / 1e6)) + " MB");
}

void write_snapshot(const System& sys, const SceneDesc& scene, const std::string& dir) {
  const std::string path = snapshot_path(dir, sys.step_index(), scene.output.format);
  if (scene.output.format == "csv")
    write_snapshot_csv(sys, path);
  else
    write_snapshot_hdf5(sys, path, scene.units);
}

}  // namespace partix::cli
