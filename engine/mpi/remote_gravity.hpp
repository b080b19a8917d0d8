#pragma once
// Gravity kernels that see every rank's particles (include/partix/mpi/
// distributed.hpp): each evaluation is collective over the communicator.
#include <memory>

#include "comm.hpp"
#include "partix/forces/gravity.hpp"

namespace partix::mpi {

// What the kernels measured in their last evaluations, for DomainStats and
// the work weights of the next decomposition.
struct ExchangeLog {
  double bytes = 0.0;                 // sent by this rank since the last reset
  double compute_s = 0.0;             // force time of this rank since the last reset, waits in MPI included
  double comm_s = 0.0;                // of which in MPI calls (transfers and waiting for the other ranks)
  std::vector<double> particle_work;  // last evaluation's interactions per particle (store order)
  double work = 0.0;                  // their sum
  void reset() { bytes = compute_s = comm_s = 0.0; }
};

// gravity.solver = "barnes-hut" or "direct" on the ranks of comm.
std::unique_ptr<ForceKernel> make_remote_gravity(const GravityDesc& d, const Comm& comm, ExchangeLog& log);

}  // namespace partix::mpi
