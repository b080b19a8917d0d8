#pragma once
// What the distributed kernels measured in their last evaluations, for
// DomainStats and the work weights of the next decomposition.
#include <cstdint>
#include <cstring>
#include <span>
#include <vector>

namespace partix::mpi {

struct ExchangeLog {
  double bytes = 0.0;                 // sent by this rank since the last reset
  double compute_s = 0.0;             // force time of this rank since the last reset, waits in MPI included
  double comm_s = 0.0;                // of which in MPI calls (transfers and waiting for the other ranks)
  std::vector<double> particle_work;  // last evaluation's interactions per particle (store order)
  double work = 0.0;                  // their sum
  void reset() { bytes = compute_s = comm_s = 0.0; }
  // particle_work as a kernel's checkpoint state (ForceKernel::save_state):
  // a resumed run's first decomposition weighs as the straight run's.
  std::vector<std::uint8_t> save_work() const {
    std::vector<std::uint8_t> b(particle_work.size() * sizeof(double));
    if (!b.empty()) std::memcpy(b.data(), particle_work.data(), b.size());
    return b;
  }
  void restore_work(std::span<const std::uint8_t> b) {
    particle_work.resize(b.size() / sizeof(double));
    if (!b.empty()) std::memcpy(particle_work.data(), b.data(), particle_work.size() * sizeof(double));
  }
};

}  // namespace partix::mpi
