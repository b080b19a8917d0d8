#include "atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "partix/core/error.hpp"

namespace partix::detail {
namespace {

bool sync_path(const std::string& p, int flags) {
  const int fd = ::open(p.c_str(), flags | O_CLOEXEC);
  if (fd < 0) return false;
  const bool ok = ::fsync(fd) == 0;
  return ::close(fd) == 0 && ok;
}

}  // namespace

void commit_temporary(const std::string& tmp, const std::string& path) {
  if (!sync_path(tmp, O_RDONLY)) {
    const std::string why = std::strerror(errno);
    std::remove(tmp.c_str());
    throw OutputError(path + ": write failed (" + why + ")");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throw OutputError(path + ": " + ec.message());
  }
  // The rename itself reaches the disk with the folder's entry; a folder
  // that cannot be synced (some file systems) changes nothing above.
  const std::string dir = std::filesystem::path(path).parent_path().string();
  sync_path(dir.empty() ? "." : dir, O_RDONLY | O_DIRECTORY);
}

}  // namespace partix::detail
