#pragma once
// Keys over one TOML table: every error names file, line, column and the
// full key path ("file:line:col: key 'a.b': what was expected").
#include <toml++/toml.h>

#include <set>
#include <string>
#include <string_view>

#include "partix/plugin/keys.hpp"

namespace partix::detail {

/// Where a validation that reports every error collects them: the first
/// message about each key, in file order.
struct ErrorSink {
  std::vector<std::string> keys;
  std::vector<std::string> messages;
};

/// Thrown (collecting) after a message went to the sink: the reader of the
/// table gives up on it, the document goes on with the next one.
struct Reported {};

class TomlKeys final : public Keys {
 public:
  TomlKeys(const toml::table& t, std::string path, std::string file, ErrorSink* sink = nullptr);

  std::optional<double> maybe_number(std::string_view key, Range r = kAny) override;
  std::optional<std::int64_t> maybe_integer(std::string_view key, std::int64_t lo, std::int64_t hi) override;
  std::optional<bool> maybe_boolean(std::string_view key) override;
  std::optional<std::string> maybe_string(std::string_view key) override;
  std::optional<std::string> maybe_choice(std::string_view key, const std::vector<std::string_view>& options) override;
  std::optional<Vec3> maybe_vec3(std::string_view key) override;
  std::optional<std::vector<double>> maybe_numbers(std::string_view key, Range r = kAny) override;
  std::vector<std::array<std::uint32_t, 2>> index_pairs(std::string_view key) override;
  std::unique_ptr<Keys> table(std::string_view key) override;
  std::vector<std::unique_ptr<Keys>> tables(std::string_view key) override;
  bool has(std::string_view key) const override { return t_.contains(key); }
  KeyKind kind(std::string_view key) const override;
  std::vector<std::string> present_keys() const override;
  void finish() override;
  [[noreturn]] void fail(std::string_view key, const std::string& what) const override;
  std::string key_path(std::string_view key) const override;
  std::string resolve_path(const std::string& path) const override;

 private:
  [[noreturn]] void fail_at(const toml::node& n, std::string_view key, const std::string& what) const;
  [[noreturn]] void raise(const std::string& message, std::string_view key) const;
  // A getter's value, or (collecting, after a bad value was reported) none:
  // the key then reads as absent and the table goes on.
  template <class F>
  auto recover(F&& f) -> decltype(f()) {
    if (!sink_) return f();
    try {
      return f();
    } catch (const Reported&) {
      return {};
    }
  }
  std::optional<double> maybe_number_impl(std::string_view key, Range r);
  std::optional<std::int64_t> maybe_integer_impl(std::string_view key, std::int64_t lo, std::int64_t hi);
  std::optional<bool> maybe_boolean_impl(std::string_view key);
  std::optional<std::string> maybe_string_impl(std::string_view key);
  std::optional<std::string> maybe_choice_impl(std::string_view key, const std::vector<std::string_view>& options);
  std::optional<Vec3> maybe_vec3_impl(std::string_view key);
  std::vector<std::array<std::uint32_t, 2>> index_pairs_impl(std::string_view key);
  std::optional<std::vector<double>> maybe_numbers_impl(std::string_view key, Range r);
  std::unique_ptr<Keys> table_impl(std::string_view key);
  std::vector<std::unique_ptr<Keys>> tables_impl(std::string_view key);
  std::string location(const toml::node* n) const;
  const toml::node* get(std::string_view key);

  const toml::table& t_;
  std::string path_;
  std::string file_;
  ErrorSink* sink_ = nullptr;
  std::set<std::string, std::less<>> asked_;
};

// Applies "a.b.c=value" to the document: value parsed as TOML, or taken as a
// string when it does not parse. Numeric segments index arrays of tables.
/// Refuses text nested deeper than the TOML parser's recursion can take
/// (SceneError with source:line), before it is parsed.
void check_nesting(std::string_view text, const std::string& source);

void apply_override(toml::table& doc, const std::string& assignment);

}  // namespace partix::detail
