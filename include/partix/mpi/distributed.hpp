#pragma once
/// \file
/// One scene on many MPI ranks (partix::mpi, built with PARTIX_MPI). Each
/// rank owns the particles of one domain, a range of Morton keys of the
/// global bounding cube balanced by the measured work of the last step
/// (GADGET's space-filling-curve decomposition); particles migrate with
/// every attribute as they cross into another domain. Gravity sees every
/// rank's particles: Barnes-Hut through locally essential trees
/// (forces/gravity_let.hpp), direct summation through an all-gather
/// summed in global id order. Boids see the agents of other ranks within
/// their radius (a halo imported at each evaluation). TBB stays the
/// parallelism inside a rank.
///
/// Every member is collective over the communicator unless it says
/// otherwise: all ranks call it, in the same order.
#include <mpi.h>

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "partix/scene/scene_desc.hpp"
#include "partix/system.hpp"

namespace partix {

/// What the domain decomposition and the gravity exchange did, summed or
/// compared over the ranks (the same on every rank).
struct DomainStats {
  int ranks = 1;
  std::uint64_t particles = 0;      ///< on all ranks
  std::uint64_t min_particles = 0;  ///< on the least loaded rank
  std::uint64_t max_particles = 0;
  double work_balance = 1.0;    ///< max / mean over ranks of the last evaluation's interactions
  std::uint64_t migrated = 0;   ///< particles that changed rank at the last decomposition
  double exchange_bytes = 0.0;  ///< bytes all ranks sent in the last step (trees, particles, boxes)
  double max_rank_bytes = 0.0;  ///< the most one rank sent in the last step
  double max_compute_s = 0.0;   ///< the longest force time of one rank in the last step (MPI waits excluded)
  double mean_compute_s = 0.0;  ///< the ranks' mean force time in the last step (MPI waits excluded)
  double max_comm_s = 0.0;      ///< the longest time one rank spent in the gravity exchange's MPI calls
  double migrate_s = 0.0;       ///< the longest time one rank spent in the last decomposition and migration
};

/// All particles' state, in id order (gather()).
struct GatheredParticles {
  std::vector<std::uint64_t> id;
  std::vector<double> x, y, z, vx, vy, vz, ax, ay, az, m;
};

class DistributedSystem {
 public:
  /// Every rank builds the scene's particles (the generators draw the same
  /// streams on every rank), keeps its share, and the first decomposition
  /// sends each particle to its domain. Throws SceneError (the same on
  /// every rank) for what cannot run on several ranks yet: adaptive,
  /// implicit, Wisdom-Holman and block-step integrators (their step sizes
  /// or Kepler parts would differ between ranks), kernels other than
  /// gravity, metric boids and the per-particle fields (uniform, drag, central,
  /// em_field), generated springs, emitters, colliders, rollback off. A
  /// failure on one rank throws on every rank (StepVetoed on the others).
  /// The run talks on its own duplicate of comm.
  DistributedSystem(const SceneDesc& scene, MPI_Comm comm);
  ~DistributedSystem();
  DistributedSystem(const DistributedSystem&) = delete;
  DistributedSystem& operator=(const DistributedSystem&) = delete;

  /// This rank's particles and engine (not collective to read; a step or
  /// an evaluation through it is).
  System& local() { return *sys_; }
  const System& local() const { return *sys_; }
  int rank() const;
  int ranks() const;

  /// Decomposition (every `rebalance_every` steps) and migration, then one
  /// step of dt on every rank. A step that fails on any rank fails on
  /// every rank, each rolled back to its last good state: the rank's own
  /// error there, StepVetoed (what failed, and where) on the others.
  void step();
  /// The same ending at t_limit at the latest (System::step_until).
  void step_until(double t_limit);
  /// Re-balances and migrates now. A rank that fails in it (out of
  /// memory) ends the job (MPI_Abort): the others wait in its collectives.
  void decompose();
  /// Steps between decompositions (1, the default, and what the program
  /// uses; a checkpoint resumes with the same bits only at 1).
  void set_rebalance_every(int steps) { rebalance_every_ = steps < 1 ? 1 : steps; }

  /// The whole system's diagnostics, summed in rank order; extra columns
  /// a flock's order parameters (over every agent, at rank 0: a gather),
  /// ranks, work_balance and exchange_bytes.
  Diagnostics diagnostics();
  DomainStats stats();
  std::uint64_t size();
  /// Every particle at rank `root` (empty elsewhere), in id order.
  GatheredParticles gather(int root = 0);

 private:
  void build_local(const SceneDesc& scene);
  std::vector<std::pair<std::string, double>> flock_measures();
  void decompose_now();
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::unique_ptr<System> sys_;
  int rebalance_every_ = 1;
};

}  // namespace partix
