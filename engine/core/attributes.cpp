#include "partix/core/attributes.hpp"

#include <deque>
#include <stdexcept>
#include <string>
#include <vector>

namespace partix {
namespace {

// One row per built-in attribute, in enumerator order.
constexpr AttrInfo kBuiltins[kBuiltinAttrCount] = {
    {"position", 3, AttrType::F64, {"x", "y", "z"}, "length"},
    {"velocity", 3, AttrType::F64, {"vx", "vy", "vz"}, "length/time"},
    {"acceleration", 3, AttrType::F64, {"ax", "ay", "az"}, "length/time^2"},
    {"mass", 1, AttrType::F64, {"mass"}, "mass", true, true},
    {"radius", 1, AttrType::F64, {"radius"}, "length", true, true},
    {"age", 1, AttrType::F64, {"age"}, "time"},
    {"lifetime", 1, AttrType::F64, {"lifetime"}, "time"},
    {"pinned", 1, AttrType::U8, {"pinned"}, ""},
    {"id", 1, AttrType::U64, {"id"}, ""},
    {"charge", 1, AttrType::F64, {"charge"}, "charge", true, false},
    {"type", 1, AttrType::U8, {"type"}, ""},
};

struct Table {
  std::vector<AttrInfo> infos{std::begin(kBuiltins), std::end(kBuiltins)};
  std::deque<std::string> names;  // owns host registrations' strings (stable addresses)
};

Table& table() {
  static Table t;
  return t;
}

}  // namespace

std::string_view particle_type_name(int type) {
  static constexpr std::string_view names[kParticleTypes] = {"gas", "halo", "disk", "bulge", "stars", "boundary"};
  return type >= 0 && type < kParticleTypes ? names[type] : std::string_view("?");
}

const AttrInfo& attr_info(Attr a) { return table().infos[static_cast<std::size_t>(a)]; }

int attr_count() { return static_cast<int>(table().infos.size()); }

std::optional<Attr> find_attribute(std::string_view name) {
  const auto& infos = table().infos;
  for (std::size_t k = 0; k < infos.size(); ++k)
    if (infos[k].name == name) return static_cast<Attr>(k);
  return std::nullopt;
}

Attr register_attribute(const AttrInfo& info) {
  Table& t = table();
  const std::string name(info.name);
  if (name.empty()) throw std::invalid_argument("register_attribute: empty name");
  if (find_attribute(name)) throw std::invalid_argument("register_attribute: '" + name + "' is already registered");
  if (info.components != 1 && info.components != 3)
    throw std::invalid_argument("register_attribute: '" + name + "' must have 1 or 3 components");
  if (t.infos.size() >= static_cast<std::size_t>(kMaxAttrs))
    throw std::invalid_argument("register_attribute: all " + std::to_string(kMaxAttrs) + " attribute ids are taken");
  AttrInfo copy = info;
  auto keep = [&](std::string_view s) -> std::string_view { return t.names.emplace_back(s); };
  copy.name = keep(info.name);
  copy.unit = keep(info.unit);
  for (int c = 0; c < 3; ++c) {
    std::string_view col = info.columns[static_cast<std::size_t>(c)];
    if (c >= info.components) {
      copy.columns[static_cast<std::size_t>(c)] = {};
      continue;
    }
    if (col.empty())
      col = info.components == 1 ? info.name : keep(name + "_" + std::string(1, static_cast<char>('x' + c)));
    copy.columns[static_cast<std::size_t>(c)] = keep(col);
  }
  t.infos.push_back(copy);
  return static_cast<Attr>(t.infos.size() - 1);
}

}  // namespace partix
