#include "partix/system.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "partix/core/error.hpp"
#include "partix/core/parallel.hpp"
#include "partix/plugin/keys.hpp"
#include "partix/spatial/neighbors.hpp"
#include "partix/spatial/octree.hpp"

namespace partix {

System::System(const SystemDesc& desc)
    : desc_(desc), integrator_(make_integrator(desc.integrator, desc.integrator_options)) {
  if (!integrator_) throw std::invalid_argument("unknown integrator '" + desc.integrator + "'");
  store_.set_uniform_mass(desc.uniform_mass);
  store_.allocate(desc.attributes);
  if (desc.threads > 0) own_arena_ = std::make_unique<oneapi::tbb::task_arena>(desc.threads);
}

System::~System() = default;

void System::add_kernel(std::unique_ptr<ForceKernel> k) {
  if (integrator_->needs_jacobian() && !k->has_jacobian())
    throw SceneError("force kernel '" + std::string(k->name()) + "' cannot supply a Jacobian, which integrator '" +
                     desc_.integrator + "' needs; choose an explicit, symplectic or adaptive integrator");
  // Block steps with a criterion (a length) evaluate subsets of targets;
  // without one every particle takes dt and any kernel serves.
  if (desc_.integrator == "block-leapfrog" && desc_.integrator_options.block.length > 0.0 && !k->accumulates_subsets())
    throw SceneError("force kernel '" + std::string(k->name()) +
                     "' cannot evaluate the forces on a subset of particles, which integrator 'block-leapfrog' "
                     "needs (only gravity can); choose another integrator");
  const KernelNeeds needs = k->needs();
  if (needs.spin) {
    if (desc_.integrator == "boris" || desc_.integrator == "wh" || desc_.integrator == "block-leapfrog")
      throw SceneError("force kernel '" + std::string(k->name()) + "' applies torques, which integrator '" +
                       desc_.integrator +
                       "' does not integrate; choose an explicit, symplectic or adaptive integrator");
    store_.enable_spin();
  }
  store_.allocate(needs.attributes);
  kernels_.push_back(std::move(k));
  potential_cache_.emplace_back();
  potential_epoch_.push_back(0);
  a_valid_ = false;
  neighbors_planned_ = false;
  octree_planned_ = false;
}

std::size_t System::add_particles(const ParticleArrays& a) {
  const std::size_t first = store_.append(a);
  a_valid_ = false;
  if (neighbors_) neighbors_->update(positions(), true);
  return first;
}

void System::add_emitter(const EmitterDesc& e) {
  store_.allocate(Attr::Age);
  store_.allocate(Attr::Lifetime);
  emitters_.emplace_back(e, desc_.seed, rng_stream(RngDomain::Emitter, emitters_.size()));
}

void System::replace_kernel(std::size_t i, std::unique_ptr<ForceKernel> k) {
  if (i >= kernels_.size()) throw std::out_of_range("System::replace_kernel: no kernel " + std::to_string(i));
  if (k->needs().spin != kernels_[i]->needs().spin)
    throw std::invalid_argument("System::replace_kernel: the replacement must apply torques exactly where '" +
                                std::string(kernels_[i]->name()) + "' does");
  store_.allocate(k->needs().attributes);
  kernels_[i] = std::move(k);
  potential_cache_[i].clear();
  potential_epoch_[i] = 0;
  a_valid_ = false;
  neighbors_planned_ = false;
  octree_planned_ = false;
}

void System::particles_migrated() {
  potential_epoch_.assign(potential_epoch_.size(), 0);
  in_arena([&] {
    if (neighbors_ && store_.size() > 0) neighbors_->update(positions(), true);
  });
}

void System::set_octree_frame(const OctreeFrame* frame) {
  if (frame)
    octree_frame_ = *frame;
  else
    octree_frame_.reset();
}

template <class F>
void System::in_arena(F&& f) const {
  if (oneapi::tbb::task_arena* arena = host_arena_ ? host_arena_ : own_arena_.get())
    arena->execute(f);
  else
    f();
}

void System::state_changed() {
  a_valid_ = false;
  potential_epoch_.assign(potential_epoch_.size(), 0);
  in_arena([&] {
    if (neighbors_ && store_.size() > 0) neighbors_->update(positions(), true);
    // The tree compares positions, not masses: a host that wrote masses
    // needs a new one for the potential of this state.
    if (octree_ && store_.size() > 0) build_octree(store_.vec(Attr::Position));
  });
}

// What a failed step restores besides positions and velocities (which the
// integrator never overwrote: it wrote the spare blocks).
struct System::SavePoint {
  std::size_t size;
  std::uint64_t next_id;
  double dt;
  std::vector<double> carries;
  std::vector<double> integrator;
};

void System::save_point(SavePoint& p) const {
  // Into the same buffers each step: no allocation once they have grown.
  p.size = store_.size();
  p.next_id = store_.next_id();
  p.dt = desc_.dt;
  p.carries.clear();
  for (const Emitter& e : emitters_) p.carries.push_back(e.carry());
  integrator_->state_into(p.integrator);
}

SystemState System::save_state() const {
  SystemState s{.time = time_,
                .time_comp = time_comp_,
                .last_dt = last_dt_,
                .dt = desc_.dt,
                .step = step_,
                .evaluations = evaluations_,
                .jacobian_products = jacobian_products_,
                .emitted = emitted_,
                .culled = culled_,
                .a_valid = a_valid_,
                .integrator = integrator_->state()};
  for (const Emitter& e : emitters_) s.emitter_carries.push_back(e.carry());
  if (neighbors_) s.neighbors = neighbors_->reference_positions();
  for (const auto& k : kernels_) s.kernels.push_back(k->save_state());
  return s;
}

void System::restore_state(const SystemState& s) {
  if (s.emitter_carries.size() != emitters_.size() || s.kernels.size() != kernels_.size())
    throw std::invalid_argument("checkpoint: " + std::to_string(s.kernels.size()) + " kernels and " +
                                std::to_string(s.emitter_carries.size()) + " emitters, the scene has " +
                                std::to_string(kernels_.size()) + " and " + std::to_string(emitters_.size()));
  time_ = s.time;
  time_comp_ = s.time_comp;
  last_dt_ = s.last_dt;
  desc_.dt = s.dt;
  step_ = s.step;
  evaluations_ = s.evaluations;
  jacobian_products_ = s.jacobian_products;
  emitted_ = s.emitted;
  culled_ = s.culled;
  a_valid_ = s.a_valid;
  integrator_->set_state(s.integrator);
  for (std::size_t k = 0; k < emitters_.size(); ++k) emitters_[k].set_carry(s.emitter_carries[k]);
  for (std::size_t k = 0; k < kernels_.size(); ++k) kernels_[k]->restore_state(s.kernels[k]);
  if (!neighbors_planned_) plan_neighbors();
  if (neighbors_) neighbors_->restore(positions(), s.neighbors);
  potential_epoch_.assign(potential_epoch_.size(), 0);
}

void System::roll_back(const SavePoint& p) {
  a_valid_ = false;
  desc_.dt = p.dt;
  integrator_->set_state(p.integrator);
  for (std::size_t k = 0; k < emitters_.size(); ++k) emitters_[k].set_carry(p.carries[k]);
  if (store_.next_id() == p.next_id) return;
  // Particles emitted in the failed step go again (ids are never reused).
  const std::size_t n = store_.size();
  std::vector<std::uint8_t> keep(n);
  const std::uint64_t* ids = store_.ids();
  for (std::size_t i = 0; i < n; ++i) keep[i] = ids[i] < p.next_id;
  std::vector<std::uint32_t> old_index;
  for (std::uint32_t i = 0; i < n; ++i)
    if (keep[i]) old_index.push_back(i);
  store_.compact(keep);
  emitted_ -= n - old_index.size();
  // Never observed, so the same ids go to the particles emitted on retry,
  // which then match a run that never failed.
  store_.rewind_ids(p.next_id);
  for (auto& k : kernels_) k->on_reindex(old_index, n);
  if (neighbors_) neighbors_->update(positions(), true);
}

void System::step() { step_until(std::numeric_limits<double>::infinity()); }

void System::step_until(double t_limit) {
  const double t = time();
  if (!(t_limit > t))
    throw std::invalid_argument("step_until: the limit t = " + format_number(t_limit) +
                                " is not after the current time " + format_number(t));
  // A sliver of a step left before the limit would cost a whole step for
  // nothing (and lose digits): the step stretches by up to 1e-6 instead.
  const double h = t_limit - t <= desc_.dt * (1.0 + 1e-6) ? t_limit - t : desc_.dt;
  in_arena([&] {
    {
      ScopedTimer whole(profile_, "step");
      if (!before_) before_ = std::make_unique<SavePoint>();
      const SavePoint& before = *before_;
      save_point(*before_);
      voted_ = false;
      try {
        emit(h);
        rebuild();
        integrate(h, t_limit);
      } catch (...) {
        if (commit_vote_ && !voted_) {
          int code = 3;
          try {
            throw;
          } catch (const NonFiniteError&) {
            code = 1;
          } catch (const SolverError&) {
            code = 2;
          } catch (...) {
          }
          voted_ = true;
          commit_vote_(code);
        }
        roll_back(before);
        throw;
      }
      collide();
      cull();
    }
    observe();
  });
}

void System::observe_now() {
  in_arena([&] {
    for (auto& f : observers_) f(*this);
  });
}

void System::emit(double h) {
  ScopedTimer t(profile_, "emit");
  for (Emitter& e : emitters_) {
    const std::size_t made = e.emit(store_, time(), h);
    emitted_ += made;
    if (made) a_valid_ = false;
  }
}

void System::rebuild() {
  // Neighbour search (grid or k-d tree) is rebuilt here when some kernel
  // declares NeighborNeeds, and only when stale. The octree belongs to the
  // state being evaluated, so it is built at each derivative evaluation
  // (accelerations()), planned here.
  ScopedTimer t(profile_, "rebuild");
  if (!octree_planned_) plan_octree();
  if (!neighbors_planned_) plan_neighbors();
  if (!neighbors_) return;
  wrap_periodic();
  const std::int64_t every = desc_.neighbors.reorder_every;
  const bool reorder = every > 0 && step_ % every == 0 && store_.size() > 1;
  if (reorder) reorder_store();
  neighbors_->update(positions(), reorder);
}

void System::integrate(double h, double t_limit) {
  ScopedTimer t(profile_, "integrate");
  double* x0 = store_.vec(Attr::Position);
  double* v0 = store_.vec(Attr::Velocity);
  double* x = desc_.rollback ? store_.back(Attr::Position) : x0;
  double* v = desc_.rollback ? store_.back(Attr::Velocity) : v0;
  PhaseSpace s{x0, v0, x, v, store_.vec(Attr::Acceleration), store_.state_len()};
  const bool a_was_valid = a_valid_;
  const double t0 = time();
  a_valid_ = false;  // the block is overwritten from here on
  const StepResult r = integrator_->step(s, a_was_valid, *this, time(), h);
  check_finite(x, v);
  if (commit_vote_) {
    voted_ = true;
    const int worst = commit_vote_(0);
    if (worst != 0) throw StepVetoed(worst, -1);
  }
  if (desc_.rollback) {
    store_.swap_back(Attr::Position);
    store_.swap_back(Attr::Velocity);
  }
  a_valid_ = r.a_valid;
  ++step_;
  {
    const double t_new = time() + r.dt_taken;
    for (std::size_t k = 0; k < kernels_.size(); ++k) {
      ForceState st = state_for(k, store_.vec(Attr::Position), store_.vec(Attr::Velocity), t_new);
      st.potential = nullptr;
      kernels_[k]->end_step(st, r.dt_taken);
    }
  }
  // Compensated (Neumaier) sum: a million steps keep the clock exact to
  // round-off instead of drifting by n * eps * t.
  const double sum = time_ + r.dt_taken;
  time_comp_ += std::abs(time_) >= std::abs(r.dt_taken) ? (time_ - sum) + r.dt_taken : (r.dt_taken - sum) + time_;
  time_ = sum;
  last_dt_ = r.dt_taken;
  if (h == t_limit - t0 && r.dt_taken == h) {
    // Landed: exactly on the limit, and the shortened step does not become
    // the step size (a fixed-step method proposes what it was given).
    time_ = t_limit;
    time_comp_ = 0.0;
    desc_.dt = std::max(r.dt_next, desc_.dt);
  } else {
    desc_.dt = r.dt_next;
  }
}

void System::collide() {
  ScopedTimer t(profile_, "collide");
  for (const auto& k : kernels_) {
    if (!k->projects()) continue;
    // The pairs of the predicted positions (the grid rebuilds; a Verlet
    // list or a k-d tree with a skin only when stale).
    if (neighbors_) neighbors_->update(positions(), false);
    ScopedTimer timer(profile_, k->name());
    k->project({.store = store_,
                .dt = last_dt_,
                .dt_nominal = desc_.dt,
                .step = step_,
                .neighbors = neighbors_.get(),
                .colliders = colliders_,
                .profile = &profile_});
    a_valid_ = false;
  }
  if (resolve_collisions(colliders_, store_) > 0) a_valid_ = false;
  for (const auto& k : kernels_)
    if (k->constrain(store_, step_, last_dt_)) a_valid_ = false;
  // Back into the periodic box after every step, so that diagnostics and
  // outputs see wrapped positions (the rebuild phase wraps again for stages).
  if (neighbors_) wrap_periodic();
}

void System::cull() {
  ScopedTimer t(profile_, "cull");
  const std::size_t n = store_.size();
  const bool by_age = store_.has(Attr::Age) && store_.has(Attr::Lifetime);
  const bool by_bounds = desc_.cull.bounds_min && desc_.cull.bounds_max;
  bool by_kernel = false;
  for (const auto& k : kernels_) by_kernel = by_kernel || k->culls();
  if (!by_age && !by_bounds && !by_kernel) return;
  std::vector<std::uint8_t> keep(n, 1);
  const std::size_t st = store_.stride();
  double* age = by_age ? store_.scalar(Attr::Age) : nullptr;
  const double* life = by_age ? store_.scalar(Attr::Lifetime) : nullptr;
  const double* x = store_.vec(Attr::Position);
  const Vec3 lo = desc_.cull.bounds_min.value_or(Vec3{}), hi = desc_.cull.bounds_max.value_or(Vec3{});
  parallel_for(n, kElementGrain, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      if (by_age) {
        // Lifetime 0 (how placed, not emitted, particles start) means no limit.
        // The step taken, not the next proposal (adaptive methods differ).
        age[i] += last_dt_;
        if (life[i] > 0.0 && age[i] >= life[i]) keep[i] = 0;
      }
      if (by_bounds)
        for (int c = 0; c < 3; ++c)
          if (!(x[c * st + i] >= lo[c] && x[c * st + i] <= hi[c])) keep[i] = 0;
    }
  });
  if (by_kernel)
    for (std::size_t k = 0; k < kernels_.size(); ++k)
      if (kernels_[k]->culls()) {
        ForceState fs = state_for(k, store_.vec(Attr::Position), store_.vec(Attr::Velocity), time());
        fs.potential = nullptr;
        kernels_[k]->cull(fs, keep);
      }
  std::vector<std::uint32_t> old_index;
  old_index.reserve(n);
  for (std::uint32_t i = 0; i < n; ++i)
    if (keep[i]) old_index.push_back(i);
  if (old_index.size() == n) return;
  culled_ += store_.compact(keep);
  for (auto& k : kernels_) k->on_reindex(old_index, n);
  // The structure's indices name removed particles now; observers and
  // snapshots may still evaluate kernels before the next rebuild.
  if (neighbors_) neighbors_->update(positions(), true);
}

void System::observe() {
  ScopedTimer t(profile_, "observe");
  for (auto& f : observers_) f(*this);
}

const Neighbors* System::prepare_neighbors() {
  in_arena([&] {
    plan_octree();
    // Built once now, so `partix info` reports its size and the first
    // diagnostics find it current.
    if (octree_ && store_.size() > 0) build_octree(store_.vec(Attr::Position));
    plan_neighbors();
    if (!neighbors_) return;
    wrap_periodic();
    neighbors_->update(positions(), false);
  });
  return neighbors_.get();
}

void System::plan_octree() {
  OctreeNeeds merged;
  std::string first;
  for (const auto& k : kernels_) {
    const OctreeNeeds o = k->needs().octree;
    if (!o.active()) continue;
    // One tree serves every kernel that walks one, so they must agree on
    // the leaves, and on the opening angle where both use the tree's.
    const bool clash = !first.empty() && (o.leaf_size != merged.leaf_size ||
                                          (o.theta >= 0.0 && merged.theta >= 0.0 && o.theta != merged.theta));
    if (clash)
      throw std::invalid_argument("kernels '" + first + "' and '" + std::string(k->name()) +
                                  "' ask for octrees with different leaf sizes or opening angles");
    const bool is_first = first.empty();
    if (is_first) first = k->name();
    merged.leaf_size = o.leaf_size;
    if (is_first || o.theta >= 0.0) merged.theta = o.theta;
  }
  if (merged.active() && merged.theta < 0.0) merged.theta = 0.5;  // no kernel reads the tree's own radii
  octree_needs_ = merged;
  if (merged.active() && !octree_) octree_ = std::make_unique<Octree>();
  if (!merged.active()) octree_.reset();
  octree_planned_ = true;
}

void System::build_octree(const double* x) const {
  ScopedTimer t(profile_, "octree");
  const std::size_t st = store_.stride();
  const double* m = store_.has(Attr::Mass) ? store_.scalar(Attr::Mass) : nullptr;
  octree_->build(x, x + st, x + 2 * st, m, store_.uniform_mass(), store_.size(),
                 {.leaf_size = octree_needs_.leaf_size,
                  .theta = octree_needs_.theta,
                  .frame = octree_frame_ ? &*octree_frame_ : nullptr});
  ++octree_epoch_;
}

ForceState System::state_for(std::size_t k, const double* x, const double* v, double t) const {
  ForceState s{store_, x, v, t, neighbors_.get(), octree_.get()};
  // A cache is told apart from a stale one by the octree build it came
  // from, so only kernels that walk the octree keep one.
  if (octree_ && kernels_[k]->needs().potential_cache) {
    std::vector<double>& cache = potential_cache_[k];
    if (cache.size() != store_.size()) {
      cache.assign(store_.size(), 0.0);
      potential_epoch_[k] = 0;
    }
    s.potential = cache.data();
    s.potential_current = potential_epoch_[k] != 0 && potential_epoch_[k] == octree_epoch_;
  }
  return s;
}

void System::ensure_accelerations() {
  if (a_valid_) return;
  in_arena([&] {
    accelerations(store_.vec(Attr::Position), store_.vec(Attr::Velocity), time(), store_.vec(Attr::Acceleration));
  });
  a_valid_ = true;
}

void System::accelerations(const double* x, const double* v, double t, double* a) { evaluate(x, v, t, a, false); }

bool System::split_magnetic(const double* x, const double* v, double t, double* a, double* omega) {
  evaluate(x, v, t, a, true);
  bool any = false;
  for (const auto& k : kernels_) any |= k->has_magnetic();
  if (!any) return false;
  const std::size_t len = store_.vec_len();
  parallel_for(len, kElementGrain, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) omega[i] = 0.0;
  });
  for (std::size_t k = 0; k < kernels_.size(); ++k)
    if (kernels_[k]->has_magnetic()) {
      ForceState s = state_for(k, x, v, t);
      s.potential = nullptr;
      kernels_[k]->magnetic(s, omega);
    }
  // Pinned particles do not gyrate either.
  if (store_.has(Attr::Pinned)) {
    const std::uint8_t* pinned = store_.flags(Attr::Pinned);
    const std::size_t st = store_.stride();
    parallel_for(store_.size(), kElementGrain, [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i)
        if (pinned[i]) omega[i] = omega[st + i] = omega[2 * st + i] = 0.0;
    });
  }
  return true;
}

void System::evaluate(const double* x, const double* v, double t, double* a, bool split) {
  ++evaluations_;
  if (!octree_planned_) plan_octree();
  const std::size_t len = store_.state_len();
  parallel_for(len, kElementGrain, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) a[i] = 0.0;
  });
  if (octree_) build_octree(x);
  for (std::size_t k = 0; k < kernels_.size(); ++k) {
    ForceState s = state_for(k, x, v, t);
    s.split_magnetic = split;
    {
      ScopedTimer timer(profile_, kernels_[k]->name());
      kernels_[k]->accumulate(s, a);
    }
    // The cache now holds this state's potential (x is the state the tree
    // was just built from).
    if (s.potential) potential_epoch_[k] = octree_epoch_;
  }
  if (!store_.has(Attr::Pinned)) return;
  const std::uint8_t* pinned = store_.flags(Attr::Pinned);
  const std::size_t st = store_.stride();
  const int rows = store_.spin() ? 6 : 3;
  parallel_for(store_.size(), kElementGrain, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i)
      if (pinned[i])
        for (int c = 0; c < rows; ++c) a[c * st + i] = 0.0;
  });
}

void System::accelerations_of(const double* x, const double* v, double t, double* a, std::size_t len,
                              std::span<const std::uint32_t> active) {
  // Every particle at once is a full evaluation: it also fills the
  // potential caches, so a block step's closing evaluation (all bins end
  // together) leaves the diagnostics a current potential.
  const std::size_t st = len / 3;
  if (store_.size() == 0) {  // particles() = 0 reads as "every slot": padding only
    for (const std::uint32_t i : active) a[i] = a[st + i] = a[2 * st + i] = 0.0;
    return;
  }
  if (active.size() == store_.size()) {
    evaluate(x, v, t, a, false);
    return;
  }
  for (const auto& k : kernels_)
    if (!k->accumulates_subsets())
      throw std::logic_error("block time steps: kernel '" + std::string(k->name()) +
                             "' cannot evaluate the accelerations of a subset of particles");
  ++evaluations_;
  if (!octree_planned_) plan_octree();
  for (const std::uint32_t i : active) a[i] = a[st + i] = a[2 * st + i] = 0.0;
  if (octree_) build_octree(x);  // a new epoch: the potential caches are stale from here
  for (std::size_t k = 0; k < kernels_.size(); ++k) {
    ForceState s = state_for(k, x, v, t);
    s.potential = nullptr;
    ScopedTimer timer(profile_, kernels_[k]->name());
    kernels_[k]->accumulate_subset(s, a, active);
  }
  if (!store_.has(Attr::Pinned)) return;
  const std::uint8_t* pinned = store_.flags(Attr::Pinned);
  for (const std::uint32_t i : active)
    if (pinned[i]) a[i] = a[st + i] = a[2 * st + i] = 0.0;
}

void System::jacobian_product(const double* x, const double* v, double t, const double* ux, const double* uv,
                              double* out) {
  ++jacobian_products_;
  const std::size_t len = store_.vec_len();
  parallel_for(len, kElementGrain, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) out[i] = 0.0;
  });
  if (octree_ && !octree_->built_from(x, x + store_.stride(), x + 2 * store_.stride(), store_.size())) build_octree(x);
  for (std::size_t k = 0; k < kernels_.size(); ++k) {
    ForceState s = state_for(k, x, v, t);
    s.potential = nullptr;  // a Jacobian product computes no potential
    kernels_[k]->jacobian_product(s, ux, uv, out);
  }
  // Pinned particles' accelerations are held at zero, so are their rows.
  filter_constrained(out);
}

std::vector<FrequencyHint> System::frequency_hints() const {
  std::vector<FrequencyHint> out;
  for (std::size_t k = 0; k < kernels_.size(); ++k) {
    ForceState s = state_for(k, store_.vec(Attr::Position), store_.vec(Attr::Velocity), time());
    s.potential = nullptr;
    if (auto h = kernels_[k]->frequency_hint(s)) out.push_back(std::move(*h));
  }
  return out;
}

bool System::particle_energies(std::vector<double>& e) const {
  const std::size_t n = store_.size(), st = store_.stride();
  e.assign(n, 0.0);
  bool split = true;
  in_arena([&] {
    const double* x = store_.vec(Attr::Position);
    const double* v = store_.vec(Attr::Velocity);
    for (std::size_t i = 0; i < n; ++i)
      e[i] = 0.5 * store_.mass(i) * (v[i] * v[i] + v[st + i] * v[st + i] + v[2 * st + i] * v[2 * st + i]);
    if (store_.spin()) {
      const double* w = store_.angular_velocity();
      const double* r = store_.scalar(Attr::Radius);
      for (std::size_t i = 0; i < n; ++i)
        e[i] +=
            0.2 * store_.mass(i) * r[i] * r[i] * (w[i] * w[i] + w[st + i] * w[st + i] + w[2 * st + i] * w[2 * st + i]);
    }
    if (octree_ && !octree_->built_from(x, x + st, x + 2 * st, n)) build_octree(x);
    for (std::size_t k = 0; k < kernels_.size(); ++k) {
      if (!kernels_[k]->has_potential()) continue;
      const ForceState s = state_for(k, x, v, time());
      if (!kernels_[k]->particle_energies(s, e.data())) split = false;
      if (s.potential) potential_epoch_[k] = octree_epoch_;  // filled (ForceState::potential)
    }
  });
  return split;
}

bool System::conserves_energy() const {
  if (!colliders_.empty() || !emitters_.empty() || desc_.cull.bounds_min || desc_.cull.bounds_max) return false;
  for (const auto& k : kernels_)
    if (!k->conservative()) return false;
  return true;
}

std::string_view System::missing_jacobian() const {
  for (const auto& k : kernels_)
    if (!k->has_jacobian()) return k->name();
  return {};
}

KeplerPart System::kepler_part() const {
  // At most one kernel of each kind: pair gravity and a fixed mass may
  // both be present (the map drifts about the fixed mass then, and the
  // pair forces go into its kicks).
  KeplerPart out;
  std::string_view pair, fixed;
  for (const auto& k : kernels_) {
    const KeplerPart p = k->kepler_part();
    std::string_view& owner = p.fixed_gm > 0.0 ? fixed : pair;
    if (!p.any()) continue;
    if (!owner.empty())
      throw std::invalid_argument("kernels '" + std::string(owner) + "' and '" + std::string(k->name()) +
                                  "' both have a Kepler part: the Wisdom-Holman map drifts about one");
    owner = k->name();
    if (p.fixed_gm > 0.0) {
      out.fixed_gm = p.fixed_gm;
      out.centre = p.centre;
    } else {
      out.G = p.G;
    }
  }
  return out;
}

void System::masses(double* m) const {
  const std::size_t n = store_.size(), st = store_.stride();
  for (int c = 0; c < 3; ++c)
    parallel_for(st, kElementGrain, [&](std::size_t b, std::size_t e) {
      // Padding slots get mass 1, so dividing by it is harmless.
      for (std::size_t i = b; i < e; ++i) m[c * st + i] = i < n ? store_.mass(i) : 1.0;
    });
}

void System::filter_constrained(double* u) const {
  if (!store_.has(Attr::Pinned)) return;
  const std::uint8_t* pinned = store_.flags(Attr::Pinned);
  const std::size_t st = store_.stride();
  parallel_for(store_.size(), kElementGrain, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i)
      if (pinned[i]) u[i] = u[st + i] = u[2 * st + i] = 0.0;
  });
}

StepCounters System::counters() const {
  StepCounters c = integrator_->counters();
  c.accepted = step_;
  c.evaluations = evaluations_;
  c.jacobian_products = jacobian_products_;
  return c;
}

void System::check_finite(const double* x, const double* v) const {
  // Lowest offending index wins, whatever the thread count, so the report is
  // deterministic.
  const std::size_t n = store_.size(), st = store_.stride();
  const double* arrays[2] = {x, v};
  const int rows = store_.spin() ? 6 : 3;
  auto finite_rows = [&](const double* p, std::size_t i) {
    for (int c = 0; c < rows; ++c)
      if (!std::isfinite(p[c * st + i])) return false;
    return true;
  };
  const std::size_t blocks = (n + kReduceBlock - 1) / kReduceBlock;
  // One block needs no heap: small systems run this check every step.
  std::size_t one = SIZE_MAX;
  std::vector<std::size_t> many(blocks > 1 ? blocks : 0, SIZE_MAX);
  std::span<std::size_t> first = blocks > 1 ? std::span<std::size_t>(many) : std::span<std::size_t>(&one, blocks);
  // A block's rows first as one OR of "exponent all ones" (an integer
  // reduction, which vectorises where a floating one may not), the
  // particles one by one only in a block that has a non-finite value.
  auto block_finite = [&](std::size_t i0, std::size_t i1) {
    constexpr std::uint64_t kExponent = 0x7ff0000000000000ull;
    std::uint64_t bad = 0;
    for (const double* p : arrays)
      for (int c = 0; c < rows; ++c) {
        const double* r = p + c * st;
        for (std::size_t i = i0; i < i1; ++i)
          bad |= static_cast<std::uint64_t>((std::bit_cast<std::uint64_t>(r[i]) & kExponent) == kExponent);
      }
    return bad == 0;
  };
  parallel_for(blocks, 1, [&](std::size_t b0, std::size_t b1) {
    for (std::size_t b = b0; b < b1; ++b) {
      const std::size_t i0 = b * kReduceBlock, i1 = std::min(n, (b + 1) * kReduceBlock);
      if (block_finite(i0, i1)) continue;
      for (std::size_t i = i0; i < i1 && first[b] == SIZE_MAX; ++i)
        for (const double* p : arrays)
          if (!finite_rows(p, i)) first[b] = i;
    }
  });
  for (std::size_t i : first) {
    if (i == SIZE_MAX) continue;
    const bool bad_x = !finite_rows(x, i);
    const bool bad_v = !std::isfinite(v[i]) || !std::isfinite(v[st + i]) || !std::isfinite(v[2 * st + i]);
    throw NonFiniteError(step_ + 1, store_.ids()[i],
                         bad_x   ? "position"
                         : bad_v ? "velocity"
                                 : "angular velocity",
                         desc_.rollback
                             ? "; the state of the last good step is kept"
                             : "; the state is left as the failed step made it (simulation.rollback is off)");
  }
}

Diagnostics System::diagnostics() const {
  Diagnostics d;
  in_arena([&] {
    const std::size_t st = store_.stride();
    const double* x = store_.vec(Attr::Position);
    const double* v = store_.vec(Attr::Velocity);
    // kinetic, momentum (3), angular momentum (3)
    const auto sums = deterministic_sum<7>(store_.size(), [&](std::size_t i, std::array<double, 7>& acc) {
      const double m = store_.mass(i);
      const double px = x[i], py = x[st + i], pz = x[2 * st + i];
      const double vx = v[i], vy = v[st + i], vz = v[2 * st + i];
      acc[0] += 0.5 * m * (vx * vx + vy * vy + vz * vz);
      acc[1] += m * vx;
      acc[2] += m * vy;
      acc[3] += m * vz;
      acc[4] += m * (py * vz - pz * vy);
      acc[5] += m * (pz * vx - px * vz);
      acc[6] += m * (px * vy - py * vx);
    });
    d.step = step_;
    d.time = time();
    d.n = store_.size();
    d.kinetic = sums[0];
    d.momentum = {sums[1], sums[2], sums[3]};
    d.angular_momentum = {sums[4], sums[5], sums[6]};
    if (store_.spin()) {
      // Solid spheres: I = 2/5 m r^2. Their spins carry energy and angular
      // momentum that contacts exchange with the translations.
      const double* w = store_.angular_velocity();
      const double* r = store_.scalar(Attr::Radius);
      const auto spin = deterministic_sum<4>(store_.size(), [&](std::size_t i, std::array<double, 4>& acc) {
        const double inertia = 0.4 * store_.mass(i) * r[i] * r[i];
        const double wx = w[i], wy = w[st + i], wz = w[2 * st + i];
        acc[0] += 0.5 * inertia * (wx * wx + wy * wy + wz * wz);
        acc[1] += inertia * wx;
        acc[2] += inertia * wy;
        acc[3] += inertia * wz;
      });
      d.kinetic += spin[0];
      d.angular_momentum = d.angular_momentum + Vec3{spin[1], spin[2], spin[3]};
      d.extra.emplace_back("kinetic_rotation", spin[0]);
    }
    // A tree of the current state: the last evaluation's when it was this
    // state (its potential caches are then current), else a new one.
    if (octree_ && !octree_->built_from(x, x + st, x + 2 * st, store_.size())) build_octree(x);
    for (std::size_t k = 0; k < kernels_.size(); ++k) {
      if (!kernels_[k]->has_potential()) continue;
      const ForceState s = state_for(k, x, v, time());
      d.potential += kernels_[k]->potential(s);
      if (s.potential) potential_epoch_[k] = octree_epoch_;  // filled (ForceState::potential)
    }
    for (std::size_t k = 0; k < kernels_.size(); ++k) kernels_[k]->measures(state_for(k, x, v, time()), d.extra);
  });
  return d;
}

std::vector<std::string> System::describe_spatial() const {
  std::vector<std::string> out;
  if (neighbors_) out.push_back("neighbour search: " + neighbors_->describe());
  if (octree_needs_.active()) {
    std::string users;
    for (const auto& k : kernels_)
      if (k->needs().octree.active()) users += (users.empty() ? "" : ", ") + std::string(k->name());
    char buf[160];
    std::snprintf(buf, sizeof buf, "octree: Morton keys, leaf %d, theta %g, built from every evaluated state; ",
                  octree_needs_.leaf_size, octree_needs_.theta);
    out.push_back(
        buf + ("for " + users) +
        (octree_ && octree_->size() > 0
             ? "; " + std::to_string(octree_->bytes() / std::max<std::size_t>(1, octree_->size())) + " B/particle"
             : ""));
  }
  return out;
}

double System::spatial_bytes_per_particle() const {
  double b = neighbors_ ? neighbors_->bytes_per_particle() : 0.0;
  if (octree_ && octree_->size() > 0) b += static_cast<double>(octree_->bytes()) / static_cast<double>(octree_->size());
  return b;
}

}  // namespace partix
