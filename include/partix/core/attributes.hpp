#pragma once
// The attribute registry: the standard per-particle attributes and the set
// type with which kernels, integrators and outputs declare what they need.
#include <cstdint>
#include <string_view>

namespace partix {

// Standard attributes. Position, velocity, acceleration and id are always
// present; the rest are allocated only when something in the scene asks.
enum class Attr : std::uint8_t {
  Position,      // 3 doubles, length units
  Velocity,      // 3 doubles, length / time
  Acceleration,  // 3 doubles, length / time^2
  Mass,          // 1 double; absent means one uniform mass for all
  Radius,        // 1 double; used by colliders and contacts
  Age,           // 1 double, time since emission
  Lifetime,      // 1 double, age at which the particle is culled
  Pinned,        // 1 byte; pinned particles do not move
  Id,            // 1 uint64, stable across reorder, emission and removal
  kCount
};

inline constexpr int kAttrCount = static_cast<int>(Attr::kCount);

struct AttrInfo {
  std::string_view name;
  int components;
  int bytes_per_component;
};

constexpr AttrInfo attr_info(Attr a) {
  switch (a) {
    case Attr::Position:
      return {"position", 3, 8};
    case Attr::Velocity:
      return {"velocity", 3, 8};
    case Attr::Acceleration:
      return {"acceleration", 3, 8};
    case Attr::Mass:
      return {"mass", 1, 8};
    case Attr::Radius:
      return {"radius", 1, 8};
    case Attr::Age:
      return {"age", 1, 8};
    case Attr::Lifetime:
      return {"lifetime", 1, 8};
    case Attr::Pinned:
      return {"pinned", 1, 1};
    case Attr::Id:
      return {"id", 1, 8};
    case Attr::kCount:
      break;
  }
  return {"?", 0, 0};
}

// A small bit set over Attr.
class AttrSet {
 public:
  constexpr AttrSet() = default;
  constexpr AttrSet(std::initializer_list<Attr> attrs) {
    for (Attr a : attrs) insert(a);
  }
  constexpr void insert(Attr a) { bits_ |= bit(a); }
  constexpr void insert(AttrSet o) { bits_ |= o.bits_; }
  constexpr bool contains(Attr a) const { return (bits_ & bit(a)) != 0; }
  constexpr bool operator==(const AttrSet&) const = default;

 private:
  static constexpr std::uint32_t bit(Attr a) { return 1u << static_cast<int>(a); }
  std::uint32_t bits_ = 0;
};

// What every store has, whatever the scene.
inline constexpr AttrSet kCoreAttrs{Attr::Position, Attr::Velocity, Attr::Acceleration, Attr::Id};

}  // namespace partix
