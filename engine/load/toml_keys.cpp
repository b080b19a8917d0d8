#include "toml_keys.hpp"

#include <algorithm>
#include <charconv>
#include <filesystem>
#include <sstream>

#include "partix/core/error.hpp"

namespace partix::detail {
namespace {

std::string describe_value(const toml::node& n) {
  if (auto v = n.as_floating_point()) return format_number(v->get());
  if (auto v = n.as_integer()) return std::to_string(v->get());
  if (auto v = n.as_string()) return "\"" + v->get() + "\"";
  if (auto v = n.as_boolean()) return v->get() ? "true" : "false";
  if (n.is_array()) return "an array";
  if (n.is_table()) return "a table";
  return "a value of another type";
}

}  // namespace

TomlKeys::TomlKeys(const toml::table& t, std::string path, std::string file, ErrorSink* sink)
    : t_(t), path_(std::move(path)), file_(std::move(file)), sink_(sink) {}

std::string TomlKeys::key_path(std::string_view key) const {
  return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
}

std::string TomlKeys::location(const toml::node* n) const {
  if (n && n->source().path && n->source().path->rfind("--set", 0) == 0) return *n->source().path;
  std::string loc = file_;
  if (n && n->source().begin.line > 0) {
    loc += ':';
    loc += std::to_string(n->source().begin.line);
    loc += ':';
    loc += std::to_string(n->source().begin.column);
  }
  return loc;
}

void TomlKeys::fail(std::string_view key, const std::string& what) const {
  const toml::node* at = t_.get(key);
  raise(location(at ? at : &t_) + ": key '" + key_path(key) + "': " + what, key);
}

void TomlKeys::fail_at(const toml::node& n, std::string_view key, const std::string& what) const {
  raise(location(&n) + ": key '" + key_path(key) + "': " + what, key);
}

// Collecting, the first message about a key is kept (a bad value, then
// "missing required key" for the same key, is one error).
void TomlKeys::raise(const std::string& message, std::string_view key) const {
  if (!sink_) throw SceneError(message);
  const std::string full = key_path(key);
  if (std::find(sink_->keys.begin(), sink_->keys.end(), full) == sink_->keys.end()) {
    sink_->keys.push_back(full);
    sink_->messages.push_back(message);
  }
  throw Reported{};
}

const toml::node* TomlKeys::get(std::string_view key) {
  asked_.emplace(key);
  return t_.get(key);
}

std::optional<double> TomlKeys::maybe_number_impl(std::string_view key, Range r) {
  const toml::node* n = get(key);
  if (!n) return std::nullopt;
  if (!n->is_number()) fail_at(*n, key, "expected " + r.describe() + ", got " + describe_value(*n));
  const double v = n->value<double>().value();
  if (!std::isfinite(v) || !r.contains(v)) fail_at(*n, key, "expected " + r.describe() + ", got " + describe_value(*n));
  return v;
}

std::optional<std::int64_t> TomlKeys::maybe_integer_impl(std::string_view key, std::int64_t lo, std::int64_t hi) {
  const toml::node* n = get(key);
  if (!n) return std::nullopt;
  const std::string want = "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  if (!n->is_integer()) fail_at(*n, key, "expected " + want + ", got " + describe_value(*n));
  const std::int64_t v = n->as_integer()->get();
  if (v < lo || v > hi) fail_at(*n, key, "expected " + want + ", got " + describe_value(*n));
  return v;
}

std::optional<bool> TomlKeys::maybe_boolean_impl(std::string_view key) {
  const toml::node* n = get(key);
  if (!n) return std::nullopt;
  if (!n->is_boolean()) fail_at(*n, key, "expected true or false, got " + describe_value(*n));
  return n->as_boolean()->get();
}

std::optional<std::string> TomlKeys::maybe_string_impl(std::string_view key) {
  const toml::node* n = get(key);
  if (!n) return std::nullopt;
  if (!n->is_string()) fail_at(*n, key, "expected a string, got " + describe_value(*n));
  return n->as_string()->get();
}

std::optional<std::string> TomlKeys::maybe_choice_impl(std::string_view key,
                                                       const std::vector<std::string_view>& options) {
  const toml::node* n = get(key);
  if (!n) return std::nullopt;
  const std::string want = one_of(options);
  if (!n->is_string()) fail_at(*n, key, "expected " + want + ", got " + describe_value(*n));
  const std::string v = n->as_string()->get();
  for (auto o : options)
    if (o == v) return v;
  fail_at(*n, key, "expected " + want + ", got " + describe_value(*n));
}

std::optional<Vec3> TomlKeys::maybe_vec3_impl(std::string_view key) {
  const toml::node* n = get(key);
  if (!n) return std::nullopt;
  const toml::array* arr = n->as_array();
  if (!arr || arr->size() != 3) fail_at(*n, key, "expected an array of 3 numbers, got " + describe_value(*n));
  double c[3];
  for (std::size_t k = 0; k < 3; ++k) {
    const toml::node& e = *arr->get(k);
    if (!e.is_number() || !std::isfinite(e.value<double>().value()))
      fail_at(e, key,
              "expected an array of 3 finite numbers, element " + std::to_string(k) + " is " + describe_value(e));
    c[k] = e.value<double>().value();
  }
  return Vec3{c[0], c[1], c[2]};
}

std::vector<std::array<std::uint32_t, 2>> TomlKeys::index_pairs_impl(std::string_view key) {
  std::vector<std::array<std::uint32_t, 2>> out;
  const toml::node* n = get(key);
  if (!n) return out;
  const toml::array* arr = n->as_array();
  if (!arr) fail_at(*n, key, "expected an array of [i, j] index pairs, got " + describe_value(*n));
  for (const toml::node& e : *arr) {
    const toml::array* pair = e.as_array();
    bool ok = pair && pair->size() == 2;
    for (std::size_t k = 0; ok && k < 2; ++k) {
      const auto* iv = pair->get(k)->as_integer();
      ok = iv && iv->get() >= 0 && iv->get() <= 0xFFFFFFFE;
    }
    if (!ok) fail_at(e, key, "expected an [i, j] pair of particle indices >= 0, got " + describe_value(e));
    out.push_back({static_cast<std::uint32_t>(pair->get(0)->as_integer()->get()),
                   static_cast<std::uint32_t>(pair->get(1)->as_integer()->get())});
  }
  return out;
}

std::optional<std::vector<double>> TomlKeys::maybe_numbers_impl(std::string_view key, Range r) {
  const toml::node* n = get(key);
  if (!n) return std::nullopt;
  const toml::array* arr = n->as_array();
  if (!arr) fail_at(*n, key, "expected an array of numbers, got " + describe_value(*n));
  std::vector<double> out;
  for (std::size_t k = 0; k < arr->size(); ++k) {
    const toml::node& e = *arr->get(k);
    const bool ok = e.is_number() && std::isfinite(e.value<double>().value()) && r.contains(e.value<double>().value());
    if (!ok)
      fail_at(e, key,
              "expected an array of numbers, each " + r.describe() + "; element " + std::to_string(k) + " is " +
                  describe_value(e));
    out.push_back(e.value<double>().value());
  }
  return out;
}

std::unique_ptr<Keys> TomlKeys::table_impl(std::string_view key) {
  const toml::node* n = get(key);
  if (!n) return nullptr;
  if (!n->is_table()) fail_at(*n, key, "expected a table, got " + describe_value(*n));
  return std::make_unique<TomlKeys>(*n->as_table(), key_path(key), file_, sink_);
}

std::vector<std::unique_ptr<Keys>> TomlKeys::tables_impl(std::string_view key) {
  std::vector<std::unique_ptr<Keys>> out;
  const toml::node* n = get(key);
  if (!n) return out;
  const toml::array* arr = n->as_array();
  if (!arr) fail_at(*n, key, "expected an array of tables ([[" + key_path(key) + "]]), got " + describe_value(*n));
  for (std::size_t k = 0; k < arr->size(); ++k) {
    const toml::node& e = *arr->get(k);
    if (!e.is_table()) fail_at(e, key, "expected a table, got " + describe_value(e));
    out.push_back(
        std::make_unique<TomlKeys>(*e.as_table(), key_path(key) + "[" + std::to_string(k) + "]", file_, sink_));
  }
  return out;
}

std::optional<double> TomlKeys::maybe_number(std::string_view key, Range r) {
  return recover([&] { return maybe_number_impl(key, r); });
}

std::optional<std::int64_t> TomlKeys::maybe_integer(std::string_view key, std::int64_t lo, std::int64_t hi) {
  return recover([&] { return maybe_integer_impl(key, lo, hi); });
}

std::optional<bool> TomlKeys::maybe_boolean(std::string_view key) {
  return recover([&] { return maybe_boolean_impl(key); });
}

std::optional<std::string> TomlKeys::maybe_string(std::string_view key) {
  return recover([&] { return maybe_string_impl(key); });
}

std::optional<std::string> TomlKeys::maybe_choice(std::string_view key, const std::vector<std::string_view>& options) {
  return recover([&] { return maybe_choice_impl(key, options); });
}

std::optional<Vec3> TomlKeys::maybe_vec3(std::string_view key) {
  return recover([&] { return maybe_vec3_impl(key); });
}

std::vector<std::array<std::uint32_t, 2>> TomlKeys::index_pairs(std::string_view key) {
  return recover([&] { return index_pairs_impl(key); });
}

std::optional<std::vector<double>> TomlKeys::maybe_numbers(std::string_view key, Range r) {
  return recover([&] { return maybe_numbers_impl(key, r); });
}

std::unique_ptr<Keys> TomlKeys::table(std::string_view key) {
  return recover([&] { return table_impl(key); });
}

std::vector<std::unique_ptr<Keys>> TomlKeys::tables(std::string_view key) {
  return recover([&] { return tables_impl(key); });
}

KeyKind TomlKeys::kind(std::string_view key) const {
  const toml::node* n = t_.get(key);
  if (!n) return KeyKind::Absent;
  if (n->is_number()) return KeyKind::Number;
  if (n->is_boolean()) return KeyKind::Boolean;
  if (n->is_string()) return KeyKind::String;
  if (n->is_array()) return KeyKind::Array;
  if (n->is_table()) return KeyKind::Table;
  return KeyKind::Other;
}

std::vector<std::string> TomlKeys::present_keys() const {
  std::vector<std::string> out;
  for (const auto& [k, v] : t_) out.emplace_back(k.str());
  return out;
}

void TomlKeys::finish() {
  bool reported = false;
  for (const auto& [k, v] : t_) {
    if (asked_.count(k.str())) continue;
    std::string known;
    for (const auto& a : asked_) {
      if (!known.empty()) known += ", ";
      known += a;
    }
    // Collecting, every unknown key of the table is reported.
    try {
      fail_at(v, k.str(), "unknown key (known keys here: " + known + ")");
    } catch (const Reported&) {
      reported = true;
    }
  }
  if (reported) throw Reported{};
}

// The TOML parser recurses once per dotted-key part, table-header part and
// nested array or inline table: a hostile file of 50,000 parts overflows
// the stack. Scene files need a handful, so more than kMaxDepth is refused
// here, before parsing, with the line. Strings and comments are skipped.
void check_nesting(std::string_view text, const std::string& source) {
  constexpr int kMaxDepth = 64;
  int depth = 0, parts = 0, line = 1;
  char open[kMaxDepth + 2] = {};  // the bracket that opened each level
  bool before_value = true;       // on this line, no '=' seen yet (a key or a header)
  auto refuse = [&](const char* what) {
    throw SceneError(source + ":" + std::to_string(line) + ": " + what + " nested deeper than " +
                     std::to_string(kMaxDepth) + " levels (scene files need a few)");
  };
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n') {
      ++line;
      parts = 0;
      before_value = depth == 0;
    } else if (c == '#') {
      while (i + 1 < text.size() && text[i + 1] != '\n') ++i;
    } else if (c == '"' || c == '\'') {
      const bool multi = text.substr(i, 3) == std::string(3, c);
      const std::string_view close = multi ? std::string_view(c == '"' ? "\"\"\"" : "'''") : text.substr(i, 1);
      std::size_t j = i + (multi ? 3 : 1);
      for (; j < text.size(); ++j) {
        if (c == '"' && text[j] == '\\') {
          if (j + 1 < text.size() && text[j + 1] == '\n') ++line;  // a line-ending backslash
          ++j;
          continue;
        }
        if (text[j] == '\n') {
          if (!multi) break;  // the parser reports the unterminated string
          ++line;
        }
        if (text.substr(j, close.size()) == close) break;
      }
      std::size_t end = std::min(text.size(), j + close.size());
      // Up to two quotes may stand just before a multi-line string's end.
      for (int q = 0; multi && q < 2 && end < text.size() && text[end] == c; ++q) ++end;
      i = end - 1;
    } else if (c == '=') {
      before_value = false;
    } else if (c == '.' && before_value) {
      if (++parts > kMaxDepth) refuse("a dotted key or table header");
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxDepth) refuse("arrays or inline tables");
      open[depth] = c;
      if (c == '{') before_value = true, parts = 0;
    } else if (c == ']' || c == '}') {
      depth = std::max(0, depth - 1);
      if (c == '}') before_value = false;  // an inline table is a value
    } else if (c == ',' && depth > 0 && open[depth] == '{') {
      before_value = true;  // the next key of an inline table
      parts = 0;
    }
  }
}

void apply_override(toml::table& doc, const std::string& assignment) {
  const std::string where = "--set " + assignment;
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) throw SceneError(where + ": expected section.key=value");
  const std::string path = assignment.substr(0, eq), text = assignment.substr(eq + 1);
  std::vector<std::string> segs;
  for (std::size_t b = 0;;) {
    const auto e = path.find('.', b);
    segs.push_back(path.substr(b, e - b));
    if (segs.back().empty())
      throw SceneError(where + ": empty part in the key path '" + path + "' (expected section.key=value)");
    if (e == std::string::npos) break;
    b = e + 1;
  }
  if (segs.size() > 64) throw SceneError(where + ": a key path of more than 64 parts");
  check_nesting("v = " + text, where);
  // Exactly one TOML value: a line break would let a second key in.
  if (text.find_first_of("\n\r") != std::string::npos)
    throw SceneError(where + ": a --set value is one TOML value, without line breaks");
  toml::table parsed;
  try {
    parsed = toml::parse("v = " + text, std::string_view(where));
  } catch (const toml::parse_error&) {
    parsed = toml::parse("v = \"\"", std::string_view(where));
    parsed.insert_or_assign("v", toml::value<std::string>(text));
  }
  if (parsed.size() != 1) throw SceneError(where + ": a --set value is one TOML value");
  toml::node* cur = &doc;
  for (std::size_t k = 0; k + 1 < segs.size(); ++k) {
    if (toml::table* t = cur->as_table()) {
      if (!t->contains(segs[k])) t->insert(segs[k], toml::table{});
      cur = t->get(segs[k]);
    } else if (toml::array* a = cur->as_array()) {
      std::size_t idx = 0;
      auto [p, ec] = std::from_chars(segs[k].data(), segs[k].data() + segs[k].size(), idx);
      if (ec != std::errc() || p != segs[k].data() + segs[k].size() || idx >= a->size())
        throw SceneError(where + ": '" + segs[k] + "' is not an index of the array (size " + std::to_string(a->size()) +
                         ")");
      cur = a->get(idx);
    } else {
      throw SceneError(where + ": '" + segs[k] + "' is not a table");
    }
  }
  toml::table* target = cur->as_table();
  if (!target) throw SceneError(where + ": the parent of '" + segs.back() + "' is not a table");
  parsed.get("v")->visit([&](auto&& n) { target->insert_or_assign(segs.back(), std::move(n)); });
}

std::string TomlKeys::resolve_path(const std::string& path) const {
  const std::filesystem::path p(path);
  std::error_code ec;
  if (p.is_absolute() || file_.empty() || !std::filesystem::is_regular_file(file_, ec)) return path;
  return (std::filesystem::path(file_).parent_path() / p).string();
}

}  // namespace partix::detail
