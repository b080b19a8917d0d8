// CSV particle tables: a header naming the columns, one particle a row.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <fstream>

#include "particle_file_read.hpp"
#include "partix/core/error.hpp"
#include "partix/io/particle_file.hpp"
#include "partix/plugin/keys.hpp"

namespace partix {

std::vector<std::string> csv_read_columns() {
  std::vector<std::string> c = {"x", "y", "z", "vx", "vy", "vz", "mass", "type"};
  for (Attr a : detail::readable_scalars()) c.emplace_back(attr_info(a).columns[0]);
  return c;
}

std::vector<std::string> csv_skipped_columns() {
  return {"id", "ax", "ay", "az", "age", "lifetime", "pinned", "wx", "wy", "wz"};
}

namespace detail {

namespace {

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    std::string_view f = line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start);
    while (!f.empty() && (f.front() == ' ' || f.front() == '\t')) f.remove_prefix(1);
    while (!f.empty() && (f.back() == ' ' || f.back() == '\t' || f.back() == '\r')) f.remove_suffix(1);
    out.push_back(f);
    if (comma == std::string_view::npos) return out;
    start = comma + 1;
  }
}

}  // namespace

ParticleColumns read_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw SceneError(path + ": cannot open");
  std::string line;
  std::size_t lineno = 0;
  // The header: the first line that is neither blank nor a # comment.
  std::vector<std::string> names;
  while (std::getline(in, line)) {
    // A spreadsheet's byte-order mark is not part of the first name.
    if (++lineno == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[line.find_first_not_of(" \t")] == '#') continue;
    for (std::string_view f : split(line)) names.emplace_back(f);
    break;
  }
  if (names.empty()) throw SceneError(path + ": empty file (expected a header line naming the columns, x,y,z,...)");
  const std::vector<std::string> known = csv_read_columns(), skipped = csv_skipped_columns();
  auto known_list = [&] {
    std::string s;
    for (const std::string& k : known) s += (s.empty() ? "" : ", ") + k;
    return s;
  };
  // Where each recognised column lands: 0-2 position, 3-5 velocity, 6 mass,
  // 7 type, 8+ the readable scalars; -1 skipped.
  std::vector<int> slot(names.size(), -1);
  std::vector<bool> seen(known.size(), false);
  for (std::size_t c = 0; c < names.size(); ++c) {
    const auto k = std::find(known.begin(), known.end(), names[c]);
    if (k != known.end()) {
      const std::size_t idx = static_cast<std::size_t>(k - known.begin());
      if (seen[idx]) throw SceneError(path + ":" + std::to_string(lineno) + ": column '" + names[c] + "' twice");
      seen[idx] = true;
      slot[c] = static_cast<int>(idx);
    } else if (std::find(skipped.begin(), skipped.end(), names[c]) == skipped.end()) {
      throw SceneError(path + ":" + std::to_string(lineno) + ": unknown column '" + names[c] + "' (expected " +
                       known_list() + "; id, ax, ay, az, age, lifetime, pinned, wx, wy, wz are skipped)");
    }
  }
  for (int c = 0; c < 3; ++c)
    if (!seen[static_cast<std::size_t>(c)])
      throw SceneError(path + ":" + std::to_string(lineno) + ": missing column '" + known[static_cast<std::size_t>(c)] +
                       "' (x, y and z are required)");
  const bool vel = seen[3] || seen[4] || seen[5];
  if (vel && !(seen[3] && seen[4] && seen[5]))
    throw SceneError(path + ":" + std::to_string(lineno) + ": expected all of vx, vy, vz or none");
  const std::vector<Attr> scalars = readable_scalars();
  std::vector<std::vector<double>> cols(known.size());
  while (std::getline(in, line)) {
    ++lineno;
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[line.find_first_not_of(" \t")] == '#') continue;
    const std::vector<std::string_view> f = split(line);
    if (f.size() != names.size())
      throw SceneError(path + ":" + std::to_string(lineno) + ": expected " + std::to_string(names.size()) +
                       " values (as the header), got " + std::to_string(f.size()));
    for (std::size_t c = 0; c < f.size(); ++c) {
      if (slot[c] < 0) continue;
      double v = 0.0;
      const char* end = f[c].data() + f[c].size();
      const char* begin = f[c].data() + (f[c].size() > 1 && f[c][0] == '+' ? 1 : 0);  // from_chars refuses "+1"
      const auto [p, ec] = std::from_chars(begin, end, v);
      if (ec != std::errc() || p != end || !std::isfinite(v))
        throw SceneError(path + ":" + std::to_string(lineno) + ": column '" + names[c] +
                         "': expected a finite number, got \"" + std::string(f[c]) + "\"");
      cols[static_cast<std::size_t>(slot[c])].push_back(v);
    }
  }
  ParticleColumns out;
  out.n = cols[0].size();
  for (int c = 0; c < 3; ++c) {
    out.position[static_cast<std::size_t>(c)] = std::move(cols[static_cast<std::size_t>(c)]);
    if (vel) out.velocity[static_cast<std::size_t>(c)] = std::move(cols[static_cast<std::size_t>(3 + c)]);
  }
  if (seen[6]) out.mass = std::move(cols[6]);
  if (seen[7]) {
    for (std::size_t i = 0; i < cols[7].size(); ++i) {
      const double t = cols[7][i];
      if (t != std::floor(t) || t < 0 || t >= kParticleTypes)
        throw SceneError(path + ": particle " + std::to_string(i) + ": type " + format_number(t) +
                         " (expected a whole number in 0..5, GADGET's PartType)");
      out.types.push_back(static_cast<std::uint8_t>(t));
    }
    if (std::all_of(out.types.begin(), out.types.end(), [](std::uint8_t t) { return t == 1; })) out.types.clear();
  }
  for (std::size_t k = 0; k < scalars.size(); ++k)
    if (seen[8 + k]) out.scalars.emplace_back(scalars[k], std::move(cols[8 + k]));
  check_columns(out, path);
  return out;
}

}  // namespace detail
}  // namespace partix
