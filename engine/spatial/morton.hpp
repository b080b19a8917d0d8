#pragma once
// Morton (Z-order) keys: 21 bits a dimension interleaved into 63, shared by
// the octree and the MPI domain decomposition (a rank's domain is a range
// of keys, so both see the same curve).
#include <cstdint>

namespace partix::detail {

inline constexpr int kMortonBits = 21;  // per dimension: 63-bit keys
inline constexpr std::uint64_t kMortonCells = 1ull << kMortonBits;

// Spreads the low 21 bits of v so that bit k moves to bit 3k.
inline std::uint64_t morton_spread(std::uint64_t v) {
  v &= 0x1fffff;
  v = (v | v << 32) & 0x1f00000000ffffull;
  v = (v | v << 16) & 0x1f0000ff0000ffull;
  v = (v | v << 8) & 0x100f00f00f00f00full;
  v = (v | v << 4) & 0x10c30c30c30c30c3ull;
  v = (v | v << 2) & 0x1249249249249249ull;
  return v;
}

// The key of cell (cx, cy, cz), x in the highest bit of each triple.
inline std::uint64_t morton_key(std::uint64_t cx, std::uint64_t cy, std::uint64_t cz) {
  return morton_spread(cx) << 2 | morton_spread(cy) << 1 | morton_spread(cz);
}

}  // namespace partix::detail
