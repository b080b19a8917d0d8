#include "scene_dict.hpp"

#include <limits>
#include <utility>

#include "partix/core/error.hpp"

namespace py = pybind11;

namespace partix::python {
namespace {

[[noreturn]] void refuse(const std::string& source, const std::string& path, const std::string& what) {
  throw SceneError(source + ": key '" + path + "': " + what);
}

std::string join(const std::string& path, const std::string& key) { return path.empty() ? key : path + "." + key; }

// NumPy scalars and arrays become Python scalars and lists (item() and
// tolist() are NumPy's own conversions; nothing here imports NumPy).
py::object plain(py::handle v) {
  const py::handle type = py::type::handle_of(v);
  const std::string module = py::str(type.attr("__module__"));
  if (module == "numpy") {
    if (py::hasattr(v, "tolist")) return v.attr("tolist")();
  }
  return py::reinterpret_borrow<py::object>(v);
}

// As deep as a scene file may nest (the loader's check_nesting): a dict
// that contains itself stops here instead of exhausting the stack.
constexpr int kMaxDepth = 64;

toml::array to_array(py::handle seq, const std::string& source, const std::string& path, int depth);
toml::table to_table_at(py::handle mapping, const std::string& source, const std::string& path, int depth);

// Calls sink with the TOML value of v.
template <class Sink>
void convert(py::handle raw, const std::string& source, const std::string& path, int depth, Sink&& sink) {
  if (depth > kMaxDepth)
    refuse(source, path, "nested deeper than " + std::to_string(kMaxDepth) + " (a dict or list that contains itself?)");
  const py::object v = plain(raw);
  if (py::isinstance<py::bool_>(v)) return sink(v.cast<bool>());
  if (py::isinstance<py::int_>(v)) {
    // TOML integers are 64-bit; Python's are not bounded.
    int overflow = 0;
    const long long x = PyLong_AsLongLongAndOverflow(v.ptr(), &overflow);
    if (overflow != 0) refuse(source, path, "the integer " + std::string(py::str(v)) + " does not fit in 64 bits");
    return sink(static_cast<std::int64_t>(x));
  }
  if (py::isinstance<py::float_>(v)) return sink(v.cast<double>());
  if (py::isinstance<py::str>(v)) return sink(v.cast<std::string>());
  if (py::isinstance<py::dict>(v)) return sink(to_table_at(v, source, path, depth + 1));
  if (py::isinstance<py::list>(v) || py::isinstance<py::tuple>(v)) return sink(to_array(v, source, path, depth + 1));
  refuse(source, path,
         "a " + std::string(py::str(py::type::handle_of(v).attr("__name__"))) +
             " is no scene value (expected a bool, int, float, str, list, tuple or dict)");
}

toml::array to_array(py::handle seq, const std::string& source, const std::string& path, int depth) {
  toml::array out;
  std::size_t k = 0;
  for (py::handle item : seq) {
    convert(item, source, path + "[" + std::to_string(k++) + "]", depth,
            [&](auto&& value) { out.push_back(std::forward<decltype(value)>(value)); });
  }
  return out;
}

toml::table to_table_at(py::handle mapping, const std::string& source, const std::string& path, int depth) {
  if (!py::isinstance<py::dict>(mapping)) refuse(source, path.empty() ? "(scene)" : path, "expected a dict");
  toml::table out;
  for (auto [key, value] : py::reinterpret_borrow<py::dict>(mapping)) {
    if (!py::isinstance<py::str>(key))
      refuse(source, join(path, py::repr(key)), "keys are strings, as in a scene file");
    const std::string k = key.cast<std::string>();
    const std::string at = join(path, k);
    convert(value, source, at, depth, [&](auto&& v) { out.insert_or_assign(k, std::forward<decltype(v)>(v)); });
  }
  return out;
}

}  // namespace

toml::table to_table(py::handle mapping, const std::string& source, const std::string& path) {
  return to_table_at(mapping, source, path, 0);
}

}  // namespace partix::python
