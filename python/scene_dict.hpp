#pragma once
// Python values as a TOML document: the dict a user writes is the scene
// file's tables, so the loader validates it with the file's messages.
#include <pybind11/pybind11.h>

#include <toml++/toml.h>
#include <string>

namespace partix::python {

/// A mapping of str keys to TOML-like values: bool, int, float (NumPy
/// scalars too), str, lists or tuples (NumPy arrays too), and nested
/// mappings. `path` names the mapping in messages ("" at the top). Throws
/// SceneError naming the key for anything else.
toml::table to_table(pybind11::handle mapping, const std::string& source, const std::string& path);

}  // namespace partix::python
