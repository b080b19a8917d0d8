#pragma once
/// \file
/// Keys: validating access to one table of scene keys, the only way a
/// plug-in reads its parameters. The engine knows no file format; the scene
/// library implements Keys over TOML (file, line, column in every message),
/// and the same readers serve any other front end.
///
/// Every key asked for is remembered, so finish() can reject any key the
/// table has that nobody asked about, listing the known ones. Every failure
/// throws SceneError naming the full key path and what was expected.
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "partix/core/vec3.hpp"

namespace partix {

/// Accepted interval of a number; open or closed at each end.
struct Range {
  double lo = -1e308;
  double hi = 1e308;
  bool lo_open = false;
  bool hi_open = false;
  bool contains(double v) const { return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi); }
  /// "a number > 0", "a number in [0, 1)", ...
  std::string describe() const;
};
inline constexpr Range kAny{};
inline constexpr Range kPositive{0.0, 1e308, true, false};
inline constexpr Range kNonNegative{0.0, 1e308, false, false};
inline constexpr Range kUnit{0.0, 1.0, false, false};

/// What a present key holds (Absent when it is not there).
enum class KeyKind : std::uint8_t { Absent, Number, Boolean, String, Array, Table, Other };

class Keys {
 public:
  virtual ~Keys() = default;

  /// Each returns nothing when the key is absent and fails when it is
  /// present with the wrong type or out of range.
  virtual std::optional<double> maybe_number(std::string_view key, Range r = kAny) = 0;
  virtual std::optional<std::int64_t> maybe_integer(std::string_view key, std::int64_t lo, std::int64_t hi) = 0;
  virtual std::optional<bool> maybe_boolean(std::string_view key) = 0;
  virtual std::optional<std::string> maybe_string(std::string_view key) = 0;
  virtual std::optional<std::string> maybe_choice(std::string_view key,
                                                  const std::vector<std::string_view>& options) = 0;
  virtual std::optional<Vec3> maybe_vec3(std::string_view key) = 0;
  /// An array of numbers, each in r.
  virtual std::optional<std::vector<double>> maybe_numbers(std::string_view key, Range r = kAny) = 0;
  /// An array of [i, j] non-negative integer pairs (empty when absent).
  virtual std::vector<std::array<std::uint32_t, 2>> index_pairs(std::string_view key) = 0;
  /// A sub-table (null when absent) and an array of tables (empty when absent).
  virtual std::unique_ptr<Keys> table(std::string_view key) = 0;
  virtual std::vector<std::unique_ptr<Keys>> tables(std::string_view key) = 0;
  /// Whether the key is present (does not count as asking for it).
  virtual bool has(std::string_view key) const = 0;
  /// What the key holds (does not count as asking for it).
  virtual KeyKind kind(std::string_view key) const = 0;
  /// Every key present, in the table's order (for tables whose keys are
  /// names, such as `set`; asking for each still validates it).
  virtual std::vector<std::string> present_keys() const = 0;
  /// Rejects keys nobody asked for.
  virtual void finish() = 0;
  /// Throws SceneError at this table (or at the key's value when present).
  [[noreturn]] virtual void fail(std::string_view key, const std::string& what) const = 0;
  /// "forces[2].theta".
  virtual std::string key_path(std::string_view key) const = 0;
  /// A file a key names, relative to the scene file's folder (as written,
  /// when the keys do not come from a file or the path is absolute).
  virtual std::string resolve_path(const std::string& path) const { return path; }
  /// fail(), guaranteed not to return whatever the implementation.
  [[noreturn]] void reject(std::string_view key, const std::string& what) const;

  double number(std::string_view key, double fallback, Range r = kAny) {
    return maybe_number(key, r).value_or(fallback);
  }
  double require_number(std::string_view key, Range r = kAny);
  std::int64_t integer(std::string_view key, std::int64_t fallback, std::int64_t lo, std::int64_t hi) {
    return maybe_integer(key, lo, hi).value_or(fallback);
  }
  bool boolean(std::string_view key, bool fallback) { return maybe_boolean(key).value_or(fallback); }
  std::string string(std::string_view key, std::string fallback) {
    return maybe_string(key).value_or(std::move(fallback));
  }
  std::string choice(std::string_view key, std::string fallback, const std::vector<std::string_view>& options) {
    return maybe_choice(key, options).value_or(std::move(fallback));
  }
  std::string require_choice(std::string_view key, const std::vector<std::string_view>& options);
  Vec3 vec3(std::string_view key, Vec3 fallback) { return maybe_vec3(key).value_or(fallback); }
  Vec3 require_vec3(std::string_view key);
  /// Fails unless every component of lo is below hi's.
  void require_ordered(std::string_view key, const Vec3& lo, const Vec3& hi, int dims = 3) const;
};

/// "one of \"a\", \"b\"".
std::string one_of(const std::vector<std::string_view>& options);
/// Shortest text that reads back as the same double (1.15, not 1.1499...).
std::string format_number(double v);
/// "(x, y, z)" with format_number components.
std::string format_vec3(const Vec3& v);

}  // namespace partix
