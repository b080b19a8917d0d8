#pragma once
// The domain decomposition: Morton keys in the global bounding cube, split
// into P ranges of equal measured work, and the migration of particles
// (every attribute, bit for bit) to the rank whose range holds their key.
#include <cstdint>
#include <span>
#include <vector>

#include "comm.hpp"
#include "partix/core/particle_store.hpp"
#include "partix/spatial/octree.hpp"

namespace partix::mpi {

struct Migration {
  std::uint64_t moved = 0;  // particles this rank sent away
  double bytes = 0.0;       // bytes this rank sent
};

// The destination rank of each particle: key ranges balanced so that each
// holds 1/P of the total weight (weights: interactions of the last
// evaluation; at least 1 each). Exact integer sums, so every rank finds
// the same splitters.
struct Balance {
  std::vector<int> dest;  // each particle's rank
  OctreeFrame cube;       // the global bounding cube the keys were taken in
};
Balance balance(const Comm& comm, const ParticleStore& s, std::span<const double> weights);

// Sends particle i to rank dest[i]: kept ones stay in order, arrivals
// follow in rank order. Ids travel as they are; the store's next id is
// left at next_id.
Migration migrate(const Comm& comm, ParticleStore& s, std::span<const int> dest, std::uint64_t next_id);

}  // namespace partix::mpi
