#pragma once
/// \file
/// TOML scene files: parse, validate every key (type, range, unknown keys)
/// and report errors as "file:line:col: key 'a.b': what was expected".
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "partix/scene/scene_desc.hpp"

namespace partix {

/// Reads and validates a scene file. `overrides` are "section.key=value"
/// strings applied before validation (the CLI's --set). Throws SceneError.
/// Every error of a scene file, not only the first: each table is read even
/// when an earlier one failed, and each key reports its first error (in file
/// order; a file that does not parse gives its one syntax error). Empty when
/// the file reads cleanly (building the system can still fail).
std::vector<std::string> scene_file_errors(const std::string& path, std::span<const std::string> overrides = {});

/// A scene file's text, refused as load_scene() refuses it (a directory, a
/// device, over 16 MiB, unreadable). Throws SceneError.
std::string read_scene_file(const std::string& path);

SceneDesc load_scene(const std::string& path, std::span<const std::string> overrides = {});
/// Same for text in memory; `source` names it in messages.
SceneDesc parse_scene(std::string_view text, const std::string& source, std::span<const std::string> overrides = {});
/// Adds the scene library's own plug-ins to the registry (the load
/// functions call it; a host listing registry() before loading may too).
void register_scene_plugins();

}  // namespace partix
