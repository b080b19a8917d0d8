// One scene on many MPI ranks: the rank's System, the decomposition before
// its steps, and the reductions of what the ranks measure.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <exception>
#include <numeric>
#include <optional>

#include "comm.hpp"
#include "domains.hpp"
#include "partix/core/error.hpp"
#include "partix/forces/boids.hpp"
#include "partix/forces/gravity.hpp"
#include "partix/mpi/distributed.hpp"
#include "partix/plugin/registry.hpp"
#include "remote_boids.hpp"
#include "remote_gravity.hpp"

namespace partix {

// The run's own communicator (a duplicate: its messages never meet the
// host's), freed with the system.
struct OwnComm {
  explicit OwnComm(MPI_Comm c) { mpi::check(MPI_Comm_dup(c, &comm), "Comm_dup"); }
  ~OwnComm() { MPI_Comm_free(&comm); }
  OwnComm(const OwnComm&) = delete;
  OwnComm& operator=(const OwnComm&) = delete;
  MPI_Comm comm = MPI_COMM_NULL;
};

struct DistributedSystem::Impl {
  explicit Impl(MPI_Comm c) : own(c), comm(own.comm) {}
  OwnComm own;
  mpi::Comm comm;
  int failed_rank = -1;  // the first rank whose step failed, at the last vote
  mpi::ExchangeLog log;
  std::uint64_t next_id = 0;
  std::uint64_t migrated = 0;  // all ranks, last decomposition
  double step_bytes = 0.0;     // this rank, last step
  double step_compute_s = 0.0;
  double step_comm_s = 0.0;
  double step_work = 0.0;
  double migrate_s = 0.0;          // this rank, last decomposition
  std::optional<BoidsDesc> flock;  // the scene's boids, whose order parameters diagnostics report
};

namespace {

// What can run on several ranks today; the message names the way out.
void check_distributable(const SceneDesc& s) {
  const IntegratorPlugin* p = registry().integrators.find(s.system.integrator);
  const std::string& name = s.system.integrator;
  if (!p || p->family != IntegratorFamily::Fixed || name == "wh" || name == "block-leapfrog")
    throw SceneError("simulation.integrator = \"" + name +
                     "\": on several MPI ranks only fixed-step methods run (leapfrog, yoshida4, rk4, sb3a, "
                     "blanes-moan6, euler, semi-implicit-euler, midpoint, boris): adaptive, implicit, "
                     "Wisdom-Holman and block steps would choose their steps or Kepler parts on each rank "
                     "alone; run it on one rank");
  for (const ForceDesc& f : s.forces) {
    const std::string_view t = f.type();
    if (t != "gravity" && t != "boids" && t != "uniform" && t != "drag" && t != "central" && t != "em_field")
      throw SceneError("[[forces]] type = \"" + std::string(t) +
                       "\": not yet distributed over MPI ranks (gravity, boids and the per-particle fields "
                       "uniform, drag, central and em_field are); run it on one rank");
  }
  if (!s.emitters.empty())
    throw SceneError("[[emitters]]: emitters are not yet distributed over MPI ranks; run the scene on one rank");
  // A contact would re-evaluate one rank's accelerations alone.
  if (!s.system.rollback)
    throw SceneError(
        "simulation.rollback = false: on several MPI ranks a step that fails on one rank is undone on "
        "every rank, which needs each rank's last good state; leave rollback on");
  if (!s.colliders.empty())
    throw SceneError("[[colliders]]: colliders are not yet distributed over MPI ranks; run the scene on one rank");
}

// Kernels the scene's generators add (a cloth's springs) name particles by
// index, which migration changes: only these run on several ranks.
void check_kernels(const System& sys) {
  for (const auto& k : sys.kernels()) {
    const std::string_view n = k->name();
    if (n != "gravity_barnes_hut" && n != "gravity_direct" && n != "boids" && n != "uniform_field" && n != "drag" &&
        n != "central_attractor" && n != "em_field")
      throw SceneError("force kernel '" + std::string(n) +
                       "' (from the scene's generators): not yet distributed over MPI ranks; run it on one rank");
  }
}

// Rows [b, e) of the store stay; the rest go.
void keep_range(ParticleStore& s, std::size_t b, std::size_t e) {
  std::vector<std::uint8_t> keep(s.size(), 0);
  std::fill(keep.begin() + static_cast<std::ptrdiff_t>(b), keep.begin() + static_cast<std::ptrdiff_t>(e), 1);
  s.compact(keep);
}

}  // namespace

namespace {

// Runs f on every rank; a failure anywhere is a failure everywhere, so no
// rank waits in a collective the failed one never reaches.
template <class F>
void together(const mpi::Comm& comm, F&& f) {
  std::exception_ptr error;
  try {
    f();
  } catch (...) {
    error = std::current_exception();
  }
  const std::vector<int> failed = comm.allgather<int>(error ? 1 : 0);
  if (error) std::rethrow_exception(error);
  for (std::size_t r = 0; r < failed.size(); ++r)
    if (failed[r]) throw StepVetoed(3, static_cast<int>(r));
}

}  // namespace

DistributedSystem::DistributedSystem(const SceneDesc& scene, MPI_Comm comm) : impl_(std::make_unique<Impl>(comm)) {
  // The rank-local part first, agreed: a rank whose build fails (memory, a
  // file missing on its node) must not leave the others in a collective.
  together(impl_->comm, [&] { build_local(scene); });
  decompose();
  sys_->ensure_accelerations();  // collective: the gravity kernels exchange
  impl_->step_bytes = impl_->log.bytes;
  impl_->step_compute_s = impl_->log.compute_s - impl_->log.comm_s;
  impl_->step_comm_s = impl_->log.comm_s;
  impl_->step_work = impl_->log.work;
}

void DistributedSystem::build_local(const SceneDesc& scene) {
  check_distributable(scene);
  sys_ = build_system(scene);
  check_kernels(*sys_);
  // The scene's gravity kernels give way to ones that see every rank, its
  // boids to ones that see the agents of other ranks within their radius
  // (a halo). What a kernel holds is copied before it goes.
  for (std::size_t k = 0; k < sys_->kernels().size(); ++k) {
    const ForceKernel* kernel = sys_->kernels()[k].get();
    const GravityDesc* g = nullptr;
    if (auto* d = dynamic_cast<const DirectGravity*>(kernel)) g = &d->desc();
    if (auto* b = dynamic_cast<const BarnesHutGravity*>(kernel)) g = &b->desc();
    if (g) {
      const GravityDesc d = *g;
      sys_->replace_kernel(k, mpi::make_remote_gravity(d, impl_->comm, impl_->log));
    } else if (auto* b = dynamic_cast<const Boids*>(kernel)) {
      impl_->flock = b->desc();
      std::unique_ptr<ForceKernel> remote = mpi::make_remote_boids(*b, impl_->comm, impl_->log);
      sys_->replace_kernel(k, std::move(remote));
    }
  }
  // Every rank commits a step or none does (System::set_commit_vote).
  sys_->set_commit_vote([this](int code) {
    const std::vector<int> codes = impl_->comm.allgather<int>(code);
    int worst = 0;
    impl_->failed_rank = -1;
    for (std::size_t r = 0; r < codes.size(); ++r)
      if (codes[r] != 0) {
        if (impl_->failed_rank < 0) impl_->failed_rank = static_cast<int>(r);
        worst = std::max(worst, codes[r]);
      }
    return worst;
  });
  ParticleStore& s = sys_->store();
  impl_->next_id = s.next_id();
  const auto n = s.size(), p = static_cast<std::size_t>(ranks()), r = static_cast<std::size_t>(rank());
  keep_range(s, n * r / p, n * (r + 1) / p);
  s.restore_ids(impl_->next_id);
  sys_->state_changed();
}

DistributedSystem::~DistributedSystem() = default;

int DistributedSystem::rank() const { return impl_->comm.rank(); }
int DistributedSystem::ranks() const { return impl_->comm.size(); }

void DistributedSystem::decompose() {
  // Its local work sits between collectives: a rank that fails there (out
  // of memory) cannot tell the others, so it ends the job rather than
  // leave them waiting.
  try {
    decompose_now();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "partix: [MPI rank %d] the domain decomposition failed: %s\n", rank(), e.what());
    MPI_Abort(impl_->comm.get(), 4);
  }
}

void DistributedSystem::decompose_now() {
  const auto t0 = std::chrono::steady_clock::now();
  ParticleStore& s = sys_->store();
  const std::vector<double>& w = impl_->log.particle_work;
  const std::span<const double> weights = w.size() == s.size() ? std::span<const double>(w) : std::span<const double>{};
  const mpi::Balance b = mpi::balance(impl_->comm, s, weights);
  const mpi::Migration m = mpi::migrate(impl_->comm, s, b.dest, impl_->next_id);
  // Every rank's tree in the cube of the keys: the cells of one global
  // tree, of which a domain (a key range) holds whole subtrees. One rank
  // keeps the single-rank engine's own cube of each state.
  if (ranks() > 1) sys_->set_octree_frame(&b.cube);
  impl_->log.bytes += m.bytes;
  impl_->log.particle_work.clear();  // rows moved: the next evaluation measures afresh
  impl_->migrated = impl_->comm.sum(m.moved);
  sys_->particles_migrated();
  impl_->migrate_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void DistributedSystem::step() {
  impl_->log.reset();
  if (sys_->step_index() % rebalance_every_ == 0) decompose();
  try {
    sys_->step();
  } catch (const StepVetoed& e) {
    throw StepVetoed(e.kind, impl_->failed_rank);
  }
  impl_->step_bytes = impl_->log.bytes;
  impl_->step_compute_s = impl_->log.compute_s - impl_->log.comm_s;
  impl_->step_comm_s = impl_->log.comm_s;
  impl_->step_work = impl_->log.work;
}

void DistributedSystem::step_until(double t_limit) {
  impl_->log.reset();
  if (sys_->step_index() % rebalance_every_ == 0) decompose();
  try {
    sys_->step_until(t_limit);
  } catch (const StepVetoed& e) {
    throw StepVetoed(e.kind, impl_->failed_rank);
  }
  impl_->step_bytes = impl_->log.bytes;
  impl_->step_compute_s = impl_->log.compute_s - impl_->log.comm_s;
  impl_->step_comm_s = impl_->log.comm_s;
  impl_->step_work = impl_->log.work;
}

DomainStats DistributedSystem::stats() {
  struct Mine {
    std::uint64_t n;
    double work, bytes, compute, comm, migrate;
  };
  static_assert(sizeof(Mine) == 6 * 8);
  const std::vector<Mine> all =
      impl_->comm.allgather(Mine{sys_->store().size(), impl_->step_work, impl_->step_bytes, impl_->step_compute_s,
                                 impl_->step_comm_s, impl_->migrate_s});
  DomainStats d;
  d.ranks = ranks();
  d.min_particles = all[0].n;
  double work = 0.0, max_work = 0.0, compute = 0.0;
  for (const Mine& m : all) {
    d.particles += m.n;
    d.min_particles = std::min(d.min_particles, m.n);
    d.max_particles = std::max(d.max_particles, m.n);
    work += m.work, max_work = std::max(max_work, m.work);
    d.exchange_bytes += m.bytes, d.max_rank_bytes = std::max(d.max_rank_bytes, m.bytes);
    compute += m.compute, d.max_compute_s = std::max(d.max_compute_s, m.compute);
    d.max_comm_s = std::max(d.max_comm_s, m.comm);
    d.migrate_s = std::max(d.migrate_s, m.migrate);
  }
  d.work_balance = work > 0.0 ? max_work / (work / static_cast<double>(all.size())) : 1.0;
  d.migrated = impl_->migrated;
  d.mean_compute_s = compute / static_cast<double>(all.size());
  return d;
}

std::uint64_t DistributedSystem::size() { return impl_->comm.sum(sys_->store().size()); }

Diagnostics DistributedSystem::diagnostics() {
  Diagnostics d;
  together(impl_->comm, [&] { d = sys_->diagnostics(); });
  struct Sums {
    double v[8];
  };
  const std::vector<Sums> all =
      impl_->comm.allgather(Sums{{d.kinetic, d.potential, d.momentum.x, d.momentum.y, d.momentum.z,
                                  d.angular_momentum.x, d.angular_momentum.y, d.angular_momentum.z}});
  double t[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  for (const Sums& s : all)  // in rank order: the same bits on every rank
    for (int c = 0; c < 8; ++c) t[c] += s.v[c];
  Diagnostics out;
  out.step = d.step;
  out.time = d.time;
  out.n = static_cast<std::size_t>(size());
  out.kinetic = t[0], out.potential = t[1];
  out.momentum = {t[2], t[3], t[4]};
  out.angular_momentum = {t[5], t[6], t[7]};
  if (impl_->flock) out.extra = flock_measures();
  const DomainStats st = stats();
  out.extra.insert(out.extra.end(), {{"ranks", static_cast<double>(st.ranks)},
                                     {"work_balance", st.work_balance},
                                     {"exchange_bytes", st.exchange_bytes}});
  return out;
}

std::vector<std::pair<std::string, double>> DistributedSystem::flock_measures() {
  // At rank 0 over every agent (the clusters and nearest neighbours span
  // domains): a gather of the flock at each diagnostics row.
  struct Result {
    double ok, v[5];
  };
  static_assert(sizeof(Result) == 6 * 8);
  Result res{1.0, {0, 0, 0, 0, 0}};
  std::string error;
  try {
    const GatheredParticles g = gather(0);
    if (rank() == 0) {
      ParticleStore s;
      s.add(g.id.size());
      const std::size_t st = s.stride();
      double* x = s.vec(Attr::Position);
      double* v = s.vec(Attr::Velocity);
      for (std::size_t i = 0; i < g.id.size(); ++i) {
        x[i] = g.x[i], x[st + i] = g.y[i], x[2 * st + i] = g.z[i];
        v[i] = g.vx[i], v[st + i] = g.vy[i], v[2 * st + i] = g.vz[i];
      }
      const FlockMeasures m = measure_flock(s, Boids(*impl_->flock).box(), impl_->flock->radius);
      res = {1.0, {m.polarisation, m.milling, m.gyration_radius, m.mean_nn_distance, m.clusters}};
    }
  } catch (const std::exception& e) {
    res.ok = 0.0;  // said on every rank below, not left waiting in the broadcast
    error = e.what();
  }
  // A rank that failed before the gather's collective leaves the others
  // in it: only rank 0's part (the whole flock) is likely to fail.
  res = impl_->comm.broadcast(res, 0);
  if (res.ok == 0.0)
    throw std::runtime_error("the flock's order parameters at MPI rank 0: " +
                             (error.empty() ? std::string("failed there") : error));
  return {{"polarisation", res.v[0]},
          {"milling", res.v[1]},
          {"gyration_radius", res.v[2]},
          {"mean_nn_distance", res.v[3]},
          {"clusters", res.v[4]}};
}

GatheredParticles DistributedSystem::gather(int root) {
  struct Row {
    std::uint64_t id;
    double x[3], v[3], a[3], m;
  };
  static_assert(sizeof(Row) == 11 * 8);
  const ParticleStore& s = sys_->store();
  const std::size_t st = s.stride();
  const double* x = s.vec(Attr::Position);
  const double* v = s.vec(Attr::Velocity);
  const double* a = s.vec(Attr::Acceleration);
  std::vector<Row> mine(s.size());
  for (std::size_t i = 0; i < s.size(); ++i)
    mine[i] = {s.ids()[i],
               {x[i], x[st + i], x[2 * st + i]},
               {v[i], v[st + i], v[2 * st + i]},
               {a[i], a[st + i], a[2 * st + i]},
               s.mass(i)};
  const std::vector<std::vector<Row>> all = impl_->comm.gatherv(mine, root);
  GatheredParticles g;
  if (rank() != root) return g;
  std::vector<Row> rows;
  for (const auto& part : all) rows.insert(rows.end(), part.begin(), part.end());
  std::sort(rows.begin(), rows.end(), [](const Row& l, const Row& r) { return l.id < r.id; });
  for (const Row& r : rows) {
    g.id.push_back(r.id);
    g.x.push_back(r.x[0]), g.y.push_back(r.x[1]), g.z.push_back(r.x[2]);
    g.vx.push_back(r.v[0]), g.vy.push_back(r.v[1]), g.vz.push_back(r.v[2]);
    g.ax.push_back(r.a[0]), g.ay.push_back(r.a[1]), g.az.push_back(r.a[2]);
    g.m.push_back(r.m);
  }
  return g;
}

}  // namespace partix
