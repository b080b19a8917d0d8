#pragma once
/// \file
/// The attribute registry: per-particle attributes by name, shape and type,
/// and the set type with which kernels, generators and outputs declare what
/// they need. An attribute is one registration: the built-ins are one row
/// each of the table in attributes.cpp (with their enumerator here); a host
/// adds its own at run time with register_attribute(). Snapshots write
/// every allocated attribute under its registered column names.
#include <array>
#include <bit>
#include <cstdint>
#include <optional>
#include <string_view>

namespace partix {

/// Attribute ids. Position, velocity, acceleration and id are always present;
/// the rest are allocated only when something in the scene asks. Ids past
/// the built-ins belong to host registrations.
enum class Attr : std::uint8_t {
  Position,      ///< 3 doubles, length units
  Velocity,      ///< 3 doubles, length / time
  Acceleration,  ///< 3 doubles, length / time^2
  Mass,          ///< 1 double; absent means one uniform mass for all
  Radius,        ///< 1 double; used by colliders and contacts
  Age,           ///< 1 double, time since emission
  Lifetime,      ///< 1 double, age at which the particle is culled
  Pinned,        ///< 1 byte; pinned particles do not move
  Id,            ///< 1 uint64, stable across reorder, emission and removal
  Charge,        ///< 1 double, charge units (Coulomb and Lorentz forces)
  Type,          ///< 1 byte: the component (GADGET's PartType 0..5); allocated when a generator places other than 1
};

inline constexpr int kBuiltinAttrCount = 11;

/// Components as GADGET numbers them (PartType0..5), the values of
/// Attr::Type. A scene whose generators place only PartType1 (GADGET's
/// collisionless particles) has no type array.
enum class ParticleType : std::uint8_t { Gas = 0, Halo = 1, Disk = 2, Bulge = 3, Stars = 4, Boundary = 5 };
inline constexpr int kParticleTypes = 6;
/// "gas", "halo", "disk", "bulge", "stars", "boundary".
std::string_view particle_type_name(int type);
inline constexpr int kMaxAttrs = 64;  ///< built-ins plus host registrations

enum class AttrType : std::uint8_t { F64, U64, U8 };

struct AttrInfo {
  std::string_view name;                      ///< identifier in messages and outputs
  int components = 1;                         ///< 1 or 3 (a 3-vector is three blocks)
  AttrType type = AttrType::F64;              ///< element type of each component
  std::array<std::string_view, 3> columns{};  ///< CSV column name of each component
  std::string_view unit{};                    ///< for documentation: "length", "mass", ...
  bool scene_values = false;                  ///< scenes may give per-particle values (a `set` table)
  bool positive = false;                      ///< such values must be > 0
  int bytes_per_component() const { return type == AttrType::U8 ? 1 : 8; }
  int bytes() const { return components * bytes_per_component(); }
};

/// The attribute's registration. Valid for every id returned by
/// register_attribute() or named above.
const AttrInfo& attr_info(Attr a);
/// Number of registered attributes (ids 0 .. attr_count() - 1).
int attr_count();
/// The id registered under `name`, if any.
std::optional<Attr> find_attribute(std::string_view name);
/// Registers a host attribute (at set-up, before systems that use it are
/// built; not concurrently with running systems). The name must be new; the
/// strings are copied. Throws std::invalid_argument on a duplicate name, a
/// bad shape, or when all kMaxAttrs ids are taken.
Attr register_attribute(const AttrInfo& info);

/// A small bit set over Attr.
class AttrSet {
 public:
  constexpr AttrSet() = default;
  constexpr AttrSet(std::initializer_list<Attr> attrs) {
    for (Attr a : attrs) insert(a);
  }
  constexpr void insert(Attr a) { bits_ |= bit(a); }
  constexpr void insert(AttrSet o) { bits_ |= o.bits_; }
  constexpr bool contains(Attr a) const { return (bits_ & bit(a)) != 0; }
  constexpr bool contains(AttrSet o) const { return (bits_ & o.bits_) == o.bits_; }
  constexpr bool empty() const { return bits_ == 0; }
  constexpr AttrSet minus(AttrSet o) const {
    AttrSet r;
    r.bits_ = bits_ & ~o.bits_;
    return r;
  }
  constexpr bool operator==(const AttrSet&) const = default;

  /// Iteration in id order (the order of snapshot columns).
  class iterator {
   public:
    constexpr iterator(std::uint64_t rest) : rest_(rest) {}
    constexpr Attr operator*() const { return static_cast<Attr>(std::countr_zero(rest_)); }
    constexpr iterator& operator++() {
      rest_ &= rest_ - 1;
      return *this;
    }
    constexpr bool operator==(const iterator&) const = default;

   private:
    std::uint64_t rest_;
  };
  constexpr iterator begin() const { return {bits_}; }
  constexpr iterator end() const { return {0}; }

 private:
  static constexpr std::uint64_t bit(Attr a) { return std::uint64_t{1} << static_cast<int>(a); }
  std::uint64_t bits_ = 0;
};

/// What every store has, whatever the scene.
inline constexpr AttrSet kCoreAttrs{Attr::Position, Attr::Velocity, Attr::Acceleration, Attr::Id};

}  // namespace partix
