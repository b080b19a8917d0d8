#pragma once
// Scene documents as toml++ tables, for front ends inside this repository
// that build a scene without a file (the Python module turns a dict into
// one). Not installed: the public loader (partix/scene/loader.hpp) stays
// free of toml++.
#include <toml++/toml.h>
#include <span>
#include <string>

#include "partix/scene/scene_desc.hpp"

namespace partix::detail {

/// A scene file parsed (and refused) as load_scene() does, with the
/// overrides applied, before validation.
toml::table scene_document(const std::string& path, std::span<const std::string> overrides = {});

/// Validates a document as load_scene() validates a file: the same keys,
/// checks and messages. `source` begins each message; keys of a table built
/// in memory have no line, so the messages read "source: key 'a.b': ...".
/// Throws SceneError.
SceneDesc read_scene_document(const toml::table& doc, const std::string& source);

}  // namespace partix::detail
