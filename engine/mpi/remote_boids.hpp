#pragma once
// Boids on several ranks (include/partix/mpi/distributed.hpp): each
// evaluation imports from the other ranks the agents near this rank's own
// (a halo) and sums the rules in an order that gives the same bits on any
// number of ranks; each evaluation is collective over the communicator.
#include <memory>

#include "comm.hpp"
#include "exchange_log.hpp"
#include "partix/forces/boids.hpp"

namespace partix::mpi {

// Refuses (SceneError) what a halo of the interaction radius cannot serve:
// topological neighbours, whose k nearest may lie at any distance, and a
// periodic box of exactly twice the radius.
std::unique_ptr<ForceKernel> make_remote_boids(const Boids& b, const Comm& comm, ExchangeLog& log);

}  // namespace partix::mpi
