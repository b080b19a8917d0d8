#pragma once
// Gravity kernels that see every rank's particles (include/partix/mpi/
// distributed.hpp): each evaluation is collective over the communicator.
#include <memory>

#include "comm.hpp"
#include "exchange_log.hpp"
#include "partix/forces/gravity.hpp"

namespace partix::mpi {

// gravity.solver = "barnes-hut" or "direct" on the ranks of comm.
std::unique_ptr<ForceKernel> make_remote_gravity(const GravityDesc& d, const Comm& comm, ExchangeLog& log);

}  // namespace partix::mpi
