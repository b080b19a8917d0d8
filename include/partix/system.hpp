#pragma once
/// \file
/// System: the particle store plus force kernels, colliders, emitters and an
/// integrator; step() is the particle-system loop of ARCHITECTURE.md.
#include <oneapi/tbb/task_arena.h>

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "partix/core/particle_store.hpp"
#include "partix/core/vec3.hpp"
#include "partix/forces/force_kernel.hpp"
#include "partix/integrate/integrator.hpp"
#include "partix/integrate/options.hpp"
#include "partix/spatial/neighbor_types.hpp"
#include "partix/spatial/octree.hpp"
#include "partix/system/collider.hpp"
#include "partix/system/emitter.hpp"
#include "partix/system/profile.hpp"

namespace partix {

struct CullDesc {
  std::optional<Vec3> bounds_min{};  ///< particles leaving [min, max] are removed
  std::optional<Vec3> bounds_max{};
};

struct SystemDesc {
  double dt = 1e-3;                        ///< time step
  std::string integrator = "leapfrog";     ///< see integrator_names()
  IntegratorOptions integrator_options{};  ///< tolerances and controller (adaptive), Newton and CG (implicit)
  std::uint64_t seed = 1;                  ///< seeds emitters
  double uniform_mass = 1.0;               ///< mass of every particle without a Mass attribute
  AttrSet attributes;                      ///< attributes to allocate beyond what kernels declare
  CullDesc cull;
  int threads = 0;           ///< 0: the caller's arena (or TBB's default)
  NeighborDesc neighbors{};  ///< structure, reordering and skin of neighbour search
  /// Keep the last good state when a step fails: the integrator writes the
  /// new positions and velocities into spare blocks (48 B/particle, no extra
  /// pass) that are swapped in once the step passed its checks.
  bool rollback = true;
};

struct Diagnostics {
  std::int64_t step = 0;
  double time = 0.0;
  std::size_t n = 0;
  double kinetic = 0.0;
  double potential = 0.0;
  double energy() const { return kinetic + potential; }
  Vec3 momentum{};
  Vec3 angular_momentum{};
  std::vector<std::pair<std::string, double>> extra{};  ///< kernels' measures (flock order parameters, ...)
};

/// Everything a System carries between steps beyond its store: what a
/// checkpoint writes so that a resumed run continues with the same bits.
struct SystemState {
  double time = 0.0, time_comp = 0.0, last_dt = 0.0, dt = 0.0;
  std::int64_t step = 0, evaluations = 0, jacobian_products = 0;
  std::uint64_t emitted = 0, culled = 0;
  bool a_valid = false;
  std::vector<double> integrator{};                  ///< Integrator::state()
  std::vector<double> emitter_carries{};             ///< fractional particles each emitter owes
  std::vector<double> neighbors{};                   ///< Neighbors::reference_positions()
  std::vector<std::vector<std::uint8_t>> kernels{};  ///< ForceKernel::save_state() of each
};

class System final : public Derivatives {
 public:
  explicit System(const SystemDesc& desc);
  ~System() override;
  System(const System&) = delete;
  System& operator=(const System&) = delete;

  ParticleStore& store() { return store_; }
  const ParticleStore& store() const { return store_; }

  /// Appends particles from the host's arrays (ParticleStore::append) and
  /// marks accelerations and neighbour structures stale; returns the index
  /// of the first. Allocate attributes the arrays fill beforehand
  /// (SystemDesc::attributes or store().allocate()).
  std::size_t add_particles(const ParticleArrays& a);

  /// The host wrote positions, velocities or attributes in place (through
  /// store() or a view): accelerations are evaluated afresh before the next
  /// step uses them; neighbour search, the octree and the potential caches
  /// are rebuilt.
  void state_changed();

  /// Set-up. Each addition allocates the attributes it declares.
  void add_kernel(std::unique_ptr<ForceKernel> k);
  /// Puts k in the place of kernel i (an MPI run's gravity over every rank
  /// for the scene's own); accelerations are evaluated afresh.
  void replace_kernel(std::size_t i, std::unique_ptr<ForceKernel> k);
  /// Another process moved rows in and out of the store with their
  /// accelerations (the MPI domain decomposition): neighbour search and
  /// the potential caches follow; the accelerations stay valid, so the
  /// next leapfrog step needs no extra evaluation (the octree is built
  /// from each evaluated state anyway).
  void particles_migrated();
  /// Several processes step one run together (MPI ranks): vote is called
  /// exactly once a step by each, before the new state is committed, with
  /// 0 where this process's step succeeded or what failed (1 non-finite
  /// state, 2 solver failure, 3 anything else); it returns the worst code
  /// of all. A step that succeeded here but failed elsewhere is rolled back
  /// like a failed one and throws StepVetoed, so every process keeps its
  /// last good state. Null (the default): no vote.
  void set_commit_vote(std::function<int(int)> vote) { commit_vote_ = std::move(vote); }
  /// The cube the octree takes its keys in from now on (null: each
  /// state's own bounding cube, the default). MPI ranks share one.
  void set_octree_frame(const OctreeFrame* frame);
  void add_collider(std::unique_ptr<Collider> c) { colliders_.push_back(std::move(c)); }
  void add_emitter(const EmitterDesc& e);
  /// Called in the observe phase after every step (and by observe_now()).
  void add_observer(std::function<void(System&)> f) { observers_.push_back(std::move(f)); }
  /// Runs every step inside the host's arena, so the host owns the threads.
  void set_arena(oneapi::tbb::task_arena* arena) { host_arena_ = arena; }

  /// One step of dt: emit, rebuild, integrate, collide, cull, observe.
  /// Either commits a state that passed its checks, or throws
  /// NonFiniteError / SolverError and leaves the last good state in place
  /// (particles, attributes, time, step count, dt, emitters' carries), so a
  /// host may retry with a smaller dt. With desc().rollback off, a failed
  /// step leaves the state as the failure found it (the message says so).
  /// Exceptions of observers (outputs) pass through after the commit.
  void step();
  /// The same, ending at t_limit at the latest: a step that would pass it,
  /// or stop short of it by less than a millionth of a step, is shortened
  /// (or stretched) to land on it exactly, so time() == t_limit afterwards;
  /// the next step goes on with the step size from before. Any integrator,
  /// fixed or adaptive (an adaptive method may take less and land later).
  /// Throws std::invalid_argument when t_limit is not after time().
  void step_until(double t_limit);
  /// Runs the observers on the current state (the initial state, typically).
  void observe_now();
  /// Makes the acceleration attribute match the current state (snapshots).
  void ensure_accelerations();
  /// Derivatives: zero, sum of kernels, pinned particles held.
  void accelerations(const double* x, const double* v, double t, double* a) override;
  /// Block time steps: the rows of the listed particles only; refused
  /// (std::logic_error) when a kernel cannot restrict itself to targets.
  void accelerations_of(const double* x, const double* v, double t, double* a, std::size_t len,
                        std::span<const std::uint32_t> active) override;
  /// The Boris pusher's split: the kernels' magnetic parts as gyro vectors.
  bool split_magnetic(const double* x, const double* v, double t, double* a, double* omega) override;
  /// Derivatives for implicit methods: the kernels' Jacobians, masses, and
  /// pinned particles as constraints.
  void jacobian_product(const double* x, const double* v, double t, const double* ux, const double* uv,
                        double* out) override;
  std::string_view missing_jacobian() const override;
  void masses(double* m) const override;
  std::size_t particles() const override { return store_.size(); }
  /// The kernels' Kepler parts: one kernel's, or none (throws
  /// std::invalid_argument when two kernels both claim one).
  KeplerPart kepler_part() const override;
  void filter_constrained(double* u) const override;
  /// Accepted and rejected steps, derivative evaluations, solver iterations.
  StepCounters counters() const;
  /// The state between steps beyond the store (see SystemState).
  SystemState save_state() const;
  /// Takes back save_state()'s result once the store holds the particles
  /// it was saved with (same order), in a system built from the same scene.
  /// Throws std::invalid_argument when the shapes do not match.
  void restore_state(const SystemState& s);

  Diagnostics diagnostics() const;
  double time() const { return time_ + time_comp_; }
  double dt() const { return desc_.dt; }
  /// The step the integrator last took (adaptive: its accepted step; 0 before the first).
  double last_dt() const { return last_dt_; }
  void set_dt(double dt) { desc_.dt = dt; }
  std::int64_t step_index() const { return step_; }
  std::uint64_t emitted() const { return emitted_; }
  std::uint64_t culled() const { return culled_; }
  const Integrator& integrator() const { return *integrator_; }
  const std::vector<std::unique_ptr<ForceKernel>>& kernels() const { return kernels_; }
  std::span<const std::unique_ptr<Collider>> colliders() const { return colliders_; }
  std::size_t emitter_count() const { return emitters_.size(); }
  const Profile& profile() const { return profile_; }
  /// Phase and kernel timing (on by default; see Profile::set_enabled).
  void set_profiling(bool on) { profile_.set_enabled(on); }
  const SystemDesc& desc() const { return desc_; }
  /// Plans and builds neighbour search and the octree for the kernels added
  /// so far (the rebuild phase does this by itself); returns the neighbour
  /// search, null when no kernel needs it.
  /// Throws std::invalid_argument when the scene's choice cannot serve them.
  const Neighbors* prepare_neighbors();
  const Neighbors* neighbors() const { return neighbors_.get(); }
  /// The Barnes-Hut octree of the last evaluation; null when no kernel asks.
  const Octree* octree() const { return octree_.get(); }
  /// Each kernel's FrequencyHint at the current state (the stability
  /// advisor's sources besides the Jacobian).
  std::vector<FrequencyHint> frequency_hints() const;
  /// Each particle's energy in store order: kinetic (translation and spin)
  /// plus its share of every kernel's potential (ForceKernel::
  /// particle_energies). Their sum is diagnostics().energy() up to
  /// summation order. False when a kernel with a potential cannot split it.
  bool particle_energies(std::vector<double>& e) const;
  /// True when the total energy should be conserved: every kernel
  /// conservative, and no colliders, emitters or culling bounds.
  bool conserves_energy() const;
  /// Set-up remarks a front end should show (a coarse time step, ...).
  void add_warning(std::string w) { warnings_.push_back(std::move(w)); }
  const std::vector<std::string>& warnings() const { return warnings_; }
  /// One line per spatial structure the kernels asked for (`partix info`).
  std::vector<std::string> describe_spatial() const;
  /// Bytes per particle held by spatial structures (neighbour search, octree).
  double spatial_bytes_per_particle() const;

 private:
  template <class F>
  void in_arena(F&& f) const;
  struct SavePoint;
  void save_point(SavePoint& p) const;
  void roll_back(const SavePoint& p);
  void plan_octree();
  void build_octree(const double* x) const;
  ForceState state_for(std::size_t kernel, const double* x, const double* v, double t) const;
  void evaluate(const double* x, const double* v, double t, double* a, bool split);
  void emit(double h);
  void rebuild();
  void integrate(double h, double t_limit);
  void collide();
  void cull();
  void observe();
  void check_finite(const double* x, const double* v) const;
  void plan_neighbors();
  void wrap_periodic();
  void reorder_store();
  PointsView positions() const { return {store_.vec(Attr::Position), store_.stride(), store_.size()}; }

  SystemDesc desc_;
  ParticleStore store_;
  std::vector<std::unique_ptr<ForceKernel>> kernels_{};
  std::vector<std::unique_ptr<Collider>> colliders_{};
  std::vector<Emitter> emitters_{};
  std::vector<std::function<void(System&)>> observers_{};
  std::vector<std::string> warnings_{};
  std::unique_ptr<Integrator> integrator_;
  std::unique_ptr<SavePoint> before_;  ///< what a failed step restores, kept between steps for its buffers
  std::unique_ptr<oneapi::tbb::task_arena> own_arena_;
  oneapi::tbb::task_arena* host_arena_ = nullptr;
  mutable Profile profile_;  ///< timing is not state: const evaluations record too
  double time_ = 0.0;
  double time_comp_ = 0.0;  ///< compensation term of the running time sum
  double last_dt_ = 0.0;    ///< the step the integrator last took
  std::int64_t step_ = 0;
  bool a_valid_ = false;
  std::int64_t evaluations_ = 0;
  std::int64_t jacobian_products_ = 0;
  std::uint64_t emitted_ = 0;
  std::uint64_t culled_ = 0;
  std::unique_ptr<Neighbors> neighbors_;
  bool neighbors_planned_ = false;
  /// The octree and the kernels' potential caches are rebuilt from whatever
  /// state is evaluated (mutable: diagnostics() of a const system may need
  /// a tree of the current state).
  OctreeNeeds octree_needs_{};
  bool octree_planned_ = false;
  mutable std::unique_ptr<Octree> octree_;
  std::optional<OctreeFrame> octree_frame_{};
  std::function<int(int)> commit_vote_{};
  bool voted_ = false;                      ///< this step's vote is cast
  mutable std::uint64_t octree_epoch_ = 0;  ///< builds so far
  mutable std::vector<std::vector<double>> potential_cache_;
  mutable std::vector<std::uint64_t> potential_epoch_;  ///< octree build each cache belongs to (0: none)
};

}  // namespace partix
