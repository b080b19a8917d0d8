#pragma once
// Files that appear whole or not at all: written under DIR/name.tmp, then
// committed here.
#include <string>

namespace partix::detail {

/// Flushes tmp to the disk (fsync), renames it to path and syncs the
/// folder, so that neither a kill nor a crash nor a power cut leaves a
/// short file under the real name. Removes tmp and throws OutputError
/// naming path on failure.
void commit_temporary(const std::string& tmp, const std::string& path);

}  // namespace partix::detail
