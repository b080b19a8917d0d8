#include "partix/plugin/keys.hpp"

#include <charconv>

#include "partix/core/error.hpp"

namespace partix {

std::string format_number(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string format_vec3(const Vec3& v) {
  // Appends, not "(" + string: GCC 12 warns (-Wrestrict, a false positive)
  // on a literal plus a temporary string at -O3.
  std::string s(1, '(');
  s += format_number(v.x);
  s += ", ";
  s += format_number(v.y);
  s += ", ";
  s += format_number(v.z);
  s += ')';
  return s;
}

std::string Range::describe() const {
  if (lo <= -1e308 && hi >= 1e308) return "a number";
  if (hi >= 1e308) return std::string("a number ") + (lo_open ? "> " : ">= ") + format_number(lo);
  if (lo <= -1e308) return std::string("a number ") + (hi_open ? "< " : "<= ") + format_number(hi);
  return "a number in " + std::string(lo_open ? "(" : "[") + format_number(lo) + ", " + format_number(hi) +
         (hi_open ? ")" : "]");
}

std::string one_of(const std::vector<std::string_view>& options) {
  std::string want = "one of";
  for (std::size_t k = 0; k < options.size(); ++k) {
    want += k ? ", \"" : " \"";
    want += options[k];
    want += '"';
  }
  return want;
}

void Keys::reject(std::string_view key, const std::string& what) const {
  fail(key, what);
  throw SceneError(key_path(key) + ": " + what);  // for an implementation whose fail() returned
}

double Keys::require_number(std::string_view key, Range r) {
  if (auto v = maybe_number(key, r)) return *v;
  reject(key, "missing required key (expected " + r.describe() + ")");
}

std::string Keys::require_choice(std::string_view key, const std::vector<std::string_view>& options) {
  if (auto v = maybe_choice(key, options)) return *v;
  reject(key, "missing required key (expected " + one_of(options) + ")");
}

Vec3 Keys::require_vec3(std::string_view key) {
  if (auto v = maybe_vec3(key)) return *v;
  reject(key, "missing required key (expected an array of 3 numbers)");
}

void Keys::require_ordered(std::string_view key, const Vec3& lo, const Vec3& hi, int dims) const {
  for (int c = 0; c < dims; ++c)
    if (!(lo[c] < hi[c])) reject(key, "expected every component of the minimum below the maximum");
}

}  // namespace partix
