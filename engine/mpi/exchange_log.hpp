#pragma once
// What the distributed kernels measured in their last evaluations, for
// DomainStats and the work weights of the next decomposition.
#include <vector>

namespace partix::mpi {

struct ExchangeLog {
  double bytes = 0.0;                 // sent by this rank since the last reset
  double compute_s = 0.0;             // force time of this rank since the last reset, waits in MPI included
  double comm_s = 0.0;                // of which in MPI calls (transfers and waiting for the other ranks)
  std::vector<double> particle_work;  // last evaluation's interactions per particle (store order)
  double work = 0.0;                  // their sum
  void reset() { bytes = compute_s = comm_s = 0.0; }
};

}  // namespace partix::mpi
