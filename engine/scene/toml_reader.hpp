#pragma once
// Validating access to one TOML table. Every key asked for is remembered, so
// finish() can reject any key the scene has that nobody asked about, and
// every error names file, line, column and the full key path.
#include <toml++/toml.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "partix/core/vec3.hpp"

namespace partix::detail {

struct Range {
  double lo = -1e308;
  double hi = 1e308;
  bool lo_open = false;
  bool hi_open = false;
  bool contains(double v) const { return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi); }
  std::string describe() const;
};
inline constexpr Range kAny{};
inline constexpr Range kPositive{0.0, 1e308, true, false};
inline constexpr Range kNonNegative{0.0, 1e308, false, false};
inline constexpr Range kUnit{0.0, 1.0, false, false};

class TableReader {
 public:
  TableReader(const toml::table& t, std::string path, std::string file);

  double number(std::string_view key, double fallback, Range r = kAny);
  double require_number(std::string_view key, Range r = kAny);
  std::optional<double> maybe_number(std::string_view key, Range r = kAny);
  std::int64_t integer(std::string_view key, std::int64_t fallback, std::int64_t lo, std::int64_t hi);
  bool boolean(std::string_view key, bool fallback);
  std::string string(std::string_view key, std::string fallback);
  std::string choice(std::string_view key, std::string fallback, const std::vector<std::string_view>& options);
  std::string require_choice(std::string_view key, const std::vector<std::string_view>& options);
  Vec3 vec3(std::string_view key, Vec3 fallback);
  std::optional<Vec3> maybe_vec3(std::string_view key);
  // Array of [i, j] non-negative integer pairs.
  std::vector<std::array<std::uint32_t, 2>> index_pairs(std::string_view key);
  std::optional<TableReader> table(std::string_view key);
  std::vector<TableReader> tables(std::string_view key);
  // Rejects keys nobody asked for.
  void finish() const;

  [[noreturn]] void fail(std::string_view key, const std::string& what) const;
  [[noreturn]] void fail_at(const toml::node& n, std::string_view key, const std::string& what) const;
  std::string key_path(std::string_view key) const;
  std::string location(const toml::node* n) const;

 private:
  const toml::node* get(std::string_view key);
  const toml::table& t_;
  std::string path_;
  std::string file_;
  std::set<std::string, std::less<>> asked_;
};

// Applies "a.b.c=value" to the document: value parsed as TOML, or taken as a
// string when it does not parse. Numeric segments index arrays of tables.
void apply_override(toml::table& doc, const std::string& assignment);

}  // namespace partix::detail
