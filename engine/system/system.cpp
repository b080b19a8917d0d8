#include "partix/system.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "partix/core/error.hpp"
#include "partix/core/parallel.hpp"
#include "partix/spatial/neighbors.hpp"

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
  store_.allocate(k->needs().attributes);
  kernels_.push_back(std::move(k));
  a_valid_ = false;
  neighbors_planned_ = false;
}

void System::add_emitter(const EmitterDesc& e) {
  store_.allocate(Attr::Age);
  store_.allocate(Attr::Lifetime);
  emitters_.emplace_back(e, desc_.seed, emitters_.size());
}

template <class F>
void System::in_arena(F&& f) {
  if (oneapi::tbb::task_arena* arena = host_arena_ ? host_arena_ : own_arena_.get())
    arena->execute(f);
  else
    f();
}

void System::step() {
  in_arena([&] {
    {
      ScopedTimer whole(profile_, "step");
      emit();
      rebuild();
      integrate();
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

void System::emit() {
  ScopedTimer t(profile_, "emit");
  for (Emitter& e : emitters_) {
    const std::size_t made = e.emit(store_, time(), desc_.dt);
    emitted_ += made;
    if (made) a_valid_ = false;
  }
}

void System::rebuild() {
  // Neighbour search (grid or k-d tree) is rebuilt here when some kernel
  // declares NeighborNeeds, and only when stale; the octree will join it.
  ScopedTimer t(profile_, "rebuild");
  if (!neighbors_planned_) plan_neighbors();
  if (!neighbors_) return;
  wrap_periodic();
  const std::int64_t every = desc_.neighbors.reorder_every;
  const bool reorder = every > 0 && step_ % every == 0 && store_.size() > 1;
  if (reorder) reorder_store();
  neighbors_->update(positions(), reorder);
}

void System::integrate() {
  ScopedTimer t(profile_, "integrate");
  PhaseSpace s{store_.vec(Attr::Position), store_.vec(Attr::Velocity), store_.vec(Attr::Acceleration),
               store_.vec_len()};
  const StepResult r = integrator_->step(s, a_valid_, *this, time(), desc_.dt);
  a_valid_ = r.a_valid;
  ++step_;
  // Compensated (Neumaier) sum: a million steps keep the clock exact to
  // round-off instead of drifting by n * eps * t.
  const double sum = time_ + r.dt_taken;
  time_comp_ += std::abs(time_) >= std::abs(r.dt_taken) ? (time_ - sum) + r.dt_taken : (r.dt_taken - sum) + time_;
  time_ = sum;
  last_dt_ = r.dt_taken;
  desc_.dt = r.dt_next;
  check_finite();
}

void System::collide() {
  ScopedTimer t(profile_, "collide");
  if (resolve_collisions(colliders_, store_) > 0) a_valid_ = false;
  for (const auto& k : kernels_)
    if (k->constrain(store_, step_)) a_valid_ = false;
  // Back into the periodic box after every step, so that diagnostics and
  // outputs see wrapped positions (the rebuild phase wraps again for stages).
  if (neighbors_) wrap_periodic();
}

void System::cull() {
  ScopedTimer t(profile_, "cull");
  const std::size_t n = store_.size();
  const bool by_age = store_.has(Attr::Age) && store_.has(Attr::Lifetime);
  const bool by_bounds = desc_.cull.bounds_min && desc_.cull.bounds_max;
  if (!by_age && !by_bounds) return;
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
    plan_neighbors();
    if (!neighbors_) return;
    wrap_periodic();
    neighbors_->update(positions(), false);
  });
  return neighbors_.get();
}

void System::ensure_accelerations() {
  if (a_valid_) return;
  in_arena([&] {
    accelerations(store_.vec(Attr::Position), store_.vec(Attr::Velocity), time(), store_.vec(Attr::Acceleration));
  });
  a_valid_ = true;
}

void System::accelerations(const double* x, const double* v, double t, double* a) {
  ++evaluations_;
  const std::size_t len = store_.vec_len();
  parallel_for(len, kElementGrain, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) a[i] = 0.0;
  });
  const ForceState s{store_, x, v, t, neighbors_.get()};
  for (const auto& k : kernels_) {
    ScopedTimer timer(profile_, k->name());
    k->accumulate(s, a);
  }
  if (!store_.has(Attr::Pinned)) return;
  const std::uint8_t* pinned = store_.flags(Attr::Pinned);
  const std::size_t st = store_.stride();
  parallel_for(store_.size(), kElementGrain, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i)
      if (pinned[i]) a[i] = a[st + i] = a[2 * st + i] = 0.0;
  });
}

void System::jacobian_product(const double* x, const double* v, double t, const double* ux, const double* uv,
                              double* out) {
  ++jacobian_products_;
  const std::size_t len = store_.vec_len();
  parallel_for(len, kElementGrain, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) out[i] = 0.0;
  });
  const ForceState s{store_, x, v, t};
  for (const auto& k : kernels_) k->jacobian_product(s, ux, uv, out);
  // Pinned particles' accelerations are held at zero, so are their rows.
  filter_constrained(out);
}

std::string_view System::missing_jacobian() const {
  for (const auto& k : kernels_)
    if (!k->has_jacobian()) return k->name();
  return {};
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

void System::check_finite() const {
  // Lowest offending index wins, whatever the thread count, so the report is
  // deterministic.
  const std::size_t n = store_.size(), st = store_.stride();
  const double* arrays[2] = {store_.vec(Attr::Position), store_.vec(Attr::Velocity)};
  const std::size_t blocks = (n + kReduceBlock - 1) / kReduceBlock;
  // One block needs no heap: small systems run this check every step.
  std::size_t one = SIZE_MAX;
  std::vector<std::size_t> many(blocks > 1 ? blocks : 0, SIZE_MAX);
  std::span<std::size_t> first = blocks > 1 ? std::span<std::size_t>(many) : std::span<std::size_t>(&one, blocks);
  parallel_for(blocks, 1, [&](std::size_t b0, std::size_t b1) {
    for (std::size_t b = b0; b < b1; ++b)
      for (std::size_t i = b * kReduceBlock; i < std::min(n, (b + 1) * kReduceBlock) && first[b] == SIZE_MAX; ++i)
        for (const double* p : arrays)
          if (!std::isfinite(p[i]) || !std::isfinite(p[st + i]) || !std::isfinite(p[2 * st + i])) first[b] = i;
  });
  for (std::size_t i : first) {
    if (i == SIZE_MAX) continue;
    const double* x = arrays[0];
    const bool bad_x = !std::isfinite(x[i]) || !std::isfinite(x[st + i]) || !std::isfinite(x[2 * st + i]);
    throw NonFiniteError(step_, store_.ids()[i], bad_x ? "position" : "velocity");
  }
}

Diagnostics System::diagnostics() const {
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
  Diagnostics d;
  d.step = step_;
  d.time = time();
  d.n = store_.size();
  d.kinetic = sums[0];
  d.momentum = {sums[1], sums[2], sums[3]};
  d.angular_momentum = {sums[4], sums[5], sums[6]};
  const ForceState s{store_, x, v, time(), neighbors_.get()};
  for (const auto& k : kernels_)
    if (k->has_potential()) d.potential += k->potential(s);
  for (const auto& k : kernels_) k->measures(s, d.extra);
  return d;
}

}  // namespace partix
