// The distributed engine under mpirun (ctest label mpi): every test runs on
// every rank of MPI_COMM_WORLD; references that need one rank alone run on
// rank 0 (a DistributedSystem over MPI_COMM_SELF, or a plain System).
#include <gtest/gtest.h>
#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <numeric>

#include "partix/mpi/distributed.hpp"
#include "partix/partix_scene.hpp"

namespace partix {
namespace {

int world_rank() {
  int r = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}
int world_size() {
  int p = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &p);
  return p;
}
// Rank 0's value on every rank (so every rank asserts the same).
double shared(double v) {
  MPI_Bcast(&v, 1, MPI_DOUBLE, 0, MPI_COMM_WORLD);
  return v;
}

SceneDesc plummer(std::int64_t n, GravitySolver solver) {
  SceneDesc s;
  s.system.dt = 0.01;
  s.forces.push_back(GravityDesc{.solver = solver, .softening = 0.01, .theta = 0.5});
  s.generators.push_back(PlummerDesc{.count = n});
  return s;
}

SceneDesc galaxy(std::int64_t disk, std::int64_t bulge, std::int64_t halo) {
  SceneDesc s = load_scene(std::string(PARTIX_SCENES) + "/galaxy.toml");
  auto* g = s.generators[0].get_if<DiskGalaxyDesc>();
  g->disk_count = disk, g->bulge.count = bulge, g->halo.count = halo;
  return s;
}

// A plain System's particles in id order, as gather() gives them.
GatheredParticles gathered(const System& sys) {
  const ParticleStore& s = sys.store();
  std::vector<std::size_t> order(s.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return s.ids()[a] < s.ids()[b]; });
  GatheredParticles g;
  for (std::size_t i : order) {
    g.id.push_back(s.ids()[i]);
    g.x.push_back(s.component(Attr::Position, 0)[i]), g.y.push_back(s.component(Attr::Position, 1)[i]);
    g.z.push_back(s.component(Attr::Position, 2)[i]);
    g.vx.push_back(s.component(Attr::Velocity, 0)[i]), g.vy.push_back(s.component(Attr::Velocity, 1)[i]);
    g.vz.push_back(s.component(Attr::Velocity, 2)[i]);
    g.ax.push_back(s.component(Attr::Acceleration, 0)[i]), g.ay.push_back(s.component(Attr::Acceleration, 1)[i]);
    g.az.push_back(s.component(Attr::Acceleration, 2)[i]);
    g.m.push_back(s.mass(i));
  }
  return g;
}

bool same_bits(const GatheredParticles& a, const GatheredParticles& b) {
  auto eq = [](const std::vector<double>& u, const std::vector<double>& v) {
    return u.size() == v.size() && std::memcmp(u.data(), v.data(), u.size() * sizeof(double)) == 0;
  };
  return a.id == b.id && eq(a.x, b.x) && eq(a.y, b.y) && eq(a.z, b.z) && eq(a.vx, b.vx) && eq(a.vy, b.vy) &&
         eq(a.vz, b.vz) && eq(a.m, b.m);
}

// Sorted |a - a_ref| / |a_ref| over the particles (both in id order).
std::vector<double> errors(const GatheredParticles& a, const GatheredParticles& ref) {
  std::vector<double> e(a.id.size());
  for (std::size_t i = 0; i < e.size(); ++i) {
    const double dx = a.ax[i] - ref.ax[i], dy = a.ay[i] - ref.ay[i], dz = a.az[i] - ref.az[i];
    e[i] = std::sqrt((dx * dx + dy * dy + dz * dz) /
                     (ref.ax[i] * ref.ax[i] + ref.ay[i] * ref.ay[i] + ref.az[i] * ref.az[i]));
  }
  std::sort(e.begin(), e.end());
  return e;
}
double quantile(const std::vector<double>& v, double q) {
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

// On one rank the distributed engine is the single-rank engine: the
// decomposition keeps every particle, no tree arrives from elsewhere.
TEST(Distributed, OneRankGivesTheSingleRankEnginesBits) {
  if (world_rank() != 0) return;
  const SceneDesc s = plummer(3000, GravitySolver::BarnesHut);
  DistributedSystem one(s, MPI_COMM_SELF);
  auto plain = build_system(s);
  for (int k = 0; k < 10; ++k) one.step(), plain->step();
  EXPECT_TRUE(same_bits(one.gather(), gathered(*plain)));
}

// Plummer N = 1e4: the forces on P ranks against direct summation are as
// accurate as one rank's tree (median and 99th percentile within 10%).
TEST(Distributed, PlummerForcesAreAsAccurateAsOneRanksTree) {
  const SceneDesc s = plummer(10000, GravitySolver::BarnesHut);
  DistributedSystem ds(s, MPI_COMM_WORLD);
  const GatheredParticles p = ds.gather();
  double ratio50 = 0.0, ratio99 = 0.0;
  if (world_rank() == 0) {
    auto tree = build_system(s);
    tree->ensure_accelerations();
    SceneDesc d = s;
    d.forces[0].get_if<GravityDesc>()->solver = GravitySolver::Direct;
    auto direct = build_system(d);
    direct->ensure_accelerations();
    const GatheredParticles ref = gathered(*direct), one = gathered(*tree);
    EXPECT_EQ(p.id, ref.id);  // not ASSERT: the other ranks wait in shared() below
    const std::vector<double> ep = errors(p, ref), e1 = errors(one, ref);
    std::printf("Plummer N = 10000 on %d ranks: median %.3g p99 %.3g; one rank: median %.3g p99 %.3g\n", world_size(),
                quantile(ep, 0.5), quantile(ep, 0.99), quantile(e1, 0.5), quantile(e1, 0.99));
    ratio50 = quantile(ep, 0.5) / quantile(e1, 0.5);
    ratio99 = quantile(ep, 0.99) / quantile(e1, 0.99);
  }
  EXPECT_LT(shared(ratio50), 1.1);
  EXPECT_LT(shared(ratio99), 1.1);
}

// The exact energy of a gathered state: kinetic plus the pairwise
// softened potential summed directly.
double exact_energy(const GatheredParticles& g, double eps) {
  const std::size_t n = g.id.size();
  double k = 0.0, u = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    k += 0.5 * g.m[i] * (g.vx[i] * g.vx[i] + g.vy[i] * g.vy[i] + g.vz[i] * g.vz[i]);
    for (std::size_t j = i + 1; j < n; ++j) {
      const double dx = g.x[i] - g.x[j], dy = g.y[i] - g.y[j], dz = g.z[i] - g.z[j];
      u -= g.m[i] * g.m[j] / std::sqrt(dx * dx + dy * dy + dz * dz + eps * eps);
    }
  }
  return k + u;
}

// And their energies after 100 steps agree with one rank's to 1e-6: the
// exact energies of the two final states (the diagnostics' tree estimates
// differ by the trees' potential error, a few 1e-7 at the start).
TEST(Distributed, PlummerEnergyAfter100StepsAgreesWithOneRank) {
  const SceneDesc s = plummer(10000, GravitySolver::BarnesHut);
  DistributedSystem ds(s, MPI_COMM_WORLD);
  const double e0 = ds.diagnostics().energy();
  for (int k = 0; k < 100; ++k) ds.step();
  const double e = ds.diagnostics().energy();
  const GatheredParticles p = ds.gather();
  double diff = 0.0, drift = 0.0;
  if (world_rank() == 0) {
    auto one = build_system(s);
    const double e0_one = one->diagnostics().energy();
    const double x0 = exact_energy(gathered(*one), 0.01);
    for (int k = 0; k < 100; ++k) one->step();
    const double e_one = one->diagnostics().energy();
    const double x_one = exact_energy(gathered(*one), 0.01), x_p = exact_energy(p, 0.01);
    std::printf(
        "Plummer N = 10000, 100 steps: exact E on %d ranks %.12f, on one %.12f (from %.12f): |dE/E| between them "
        "%.3g, of each run %.3g and %.3g; tree estimates %.12f (from %.12f) and %.12f (from %.12f)\n",
        world_size(), x_p, x_one, x0, std::abs(x_p / x_one - 1.0), std::abs(x_p / x0 - 1.0), std::abs(x_one / x0 - 1.0),
        e, e0, e_one, e0_one);
    diff = std::abs(x_p / x_one - 1.0);
    drift = std::abs(x_one / x0 - 1.0);
  }
  EXPECT_LT(shared(diff), 1e-6);
  EXPECT_GT(shared(drift), 0.0);  // the runs did move
}

// Direct summation is summed in id order on every rank: the state has the
// same bits on any number of ranks.
TEST(Distributed, DirectSummationHasTheSameBitsOnAnyNumberOfRanks) {
  const SceneDesc s = plummer(2000, GravitySolver::Direct);
  DistributedSystem ds(s, MPI_COMM_WORLD);
  for (int k = 0; k < 20; ++k) ds.step();
  const GatheredParticles p = ds.gather();
  int same = 1;
  if (world_rank() == 0) {
    DistributedSystem one(s, MPI_COMM_SELF);
    for (int k = 0; k < 20; ++k) one.step();
    same = same_bits(p, one.gather());
  }
  EXPECT_TRUE(shared(same));
}

// A particle that crosses every domain keeps its id, mass and state: the
// run has the bits of one rank's at every step, and it visits every rank.
TEST(Distributed, ParticleCrossingEveryDomainKeepsItsIdMassAndState) {
  SceneDesc s;
  s.system.dt = 0.01;
  for (int i = 0; i < 300; ++i)
    s.bodies.push_back({.position = {i / 300.0, 0.001 * (i % 7), 0.0},
                        .velocity = {0.0, 0.0, 0.01 * (i % 3)},
                        .mass = 1.0 + 0.01 * i});
  s.bodies.push_back({.position = {-0.05, 0.0, 0.0}, .velocity = {1.1, 0.0, 0.0}, .mass = 7.0});
  s.forces.push_back(UniformFieldDesc{.g = {0.0, 0.0, -1.0}});
  const std::uint64_t fast = 300;  // the last body's id
  DistributedSystem ds(s, MPI_COMM_WORLD);
  std::unique_ptr<System> one = world_rank() == 0 ? build_system(s) : nullptr;
  std::vector<int> visited(static_cast<std::size_t>(world_size()), 0);
  int same = 1;
  for (int k = 0; k < 100; ++k) {
    ds.step();
    if (one) one->step();
    const int here = ds.local().store().find(fast) < ds.local().store().size() ? 1 : 0;
    std::vector<int> holders(visited.size());
    MPI_Allgather(&here, 1, MPI_INT, holders.data(), 1, MPI_INT, MPI_COMM_WORLD);
    EXPECT_EQ(std::accumulate(holders.begin(), holders.end(), 0), 1) << "step " << k;  // the same on every rank
    for (std::size_t r = 0; r < holders.size(); ++r) visited[r] |= holders[r];
    const GatheredParticles p = ds.gather();
    if (one) same = same && same_bits(p, gathered(*one));
  }
  EXPECT_TRUE(shared(same));
  for (std::size_t r = 0; r < visited.size(); ++r) EXPECT_TRUE(visited[r]) << "rank " << r;
  EXPECT_EQ(ds.size(), 301u);
}

// A step that fails on one rank fails on all: that rank's error there,
// StepVetoed naming it elsewhere, and every rank keeps its last good state
// (the same step index), so the run can go on together.
TEST(Distributed, AStepFailingOnOneRankIsRolledBackOnAll) {
  SceneDesc s;
  s.system.dt = 0.01;
  for (int i = 0; i < 200; ++i) s.bodies.push_back({.position = {i / 200.0, 0.0, 0.0}});
  s.forces.push_back(UniformFieldDesc{.g = {0.0, 0.0, -1.0}});
  DistributedSystem ds(s, MPI_COMM_WORLD);
  ds.step();
  ParticleStore& st = ds.local().store();
  const std::size_t i = st.find(150);
  const bool holder = i < st.size();
  int holder_rank = holder ? world_rank() : 0;
  MPI_Allreduce(MPI_IN_PLACE, &holder_rank, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
  if (holder) st.component(Attr::Velocity, 0)[i] = std::numeric_limits<double>::quiet_NaN();
  int what = 0;  // 1: NonFiniteError, 2: StepVetoed naming the holder
  try {
    ds.step();
  } catch (const NonFiniteError&) {
    what = 1;
  } catch (const StepVetoed& e) {
    what = e.rank == holder_rank && e.kind == 1 ? 2 : -1;
  }
  EXPECT_EQ(what, holder ? 1 : 2);
  EXPECT_EQ(ds.local().step_index(), 1);
  if (holder) st.component(Attr::Velocity, 0)[i] = 0.0;
  ds.step();
  EXPECT_EQ(ds.local().step_index(), 2);
  EXPECT_EQ(ds.size(), 200u);
}

// A flock's value of diagnostics column `name`.
double column(const Diagnostics& d, const std::string& name) {
  for (const auto& [k, v] : d.extra)
    if (k == name) return v;
  ADD_FAILURE() << "no diagnostics column " << name;
  return std::numeric_limits<double>::quiet_NaN();
}

// The flock on P ranks against the same scene on one rank (a
// DistributedSystem over MPI_COMM_SELF on every rank) and on one process
// without MPI (a plain System): the polarisation after each of `steps`
// steps, and whether (or how far) the agents differ at the end.
struct FlockComparison {
  bool same_bits = false;           // against one rank
  double polarisation = 0.0;        // largest |difference| of the history against one rank
  double plain_polarisation = 0.0;  // against one process without MPI
  double plain_position = 0.0;      // farthest agent from its one-process self (minimum image)
  double halo_bytes = 0.0;          // all ranks, the last step
  double first_accel = 0.0;         // the first evaluation against one process: max |da| / (1 + |a|)
};
FlockComparison compare_flock(const SceneDesc& s, int steps) {
  DistributedSystem one(s, MPI_COMM_SELF), ds(s, MPI_COMM_WORLD);
  auto plain = build_system(s);
  FlockComparison c;
  {
    // The first evaluation against the one-process kernel, before a
    // flock's chaos grows the two summation orders apart: the same
    // neighbours, to rounding.
    plain->ensure_accelerations();
    const GatheredParticles g = ds.gather(), q = gathered(*plain);
    if (world_rank() == 0 && g.id == q.id)
      for (std::size_t i = 0; i < g.id.size(); ++i) {
        const double da = std::hypot(g.ax[i] - q.ax[i], g.ay[i] - q.ay[i], g.az[i] - q.az[i]);
        c.first_accel = std::max(c.first_accel, da / (1.0 + std::hypot(q.ax[i], q.ay[i], q.az[i])));
      }
  }
  for (int k = 0; k < steps; ++k) {
    ds.step();
    one.step();
    plain->step();
    const double pd = column(ds.diagnostics(), "polarisation");
    c.polarisation = std::max(c.polarisation, std::abs(pd - column(one.diagnostics(), "polarisation")));
    c.plain_polarisation = std::max(c.plain_polarisation, std::abs(pd - column(plain->diagnostics(), "polarisation")));
  }
  c.halo_bytes = ds.stats().exchange_bytes;
  const GatheredParticles g = ds.gather(), r = one.gather(), q = gathered(*plain);
  if (world_rank() != 0) return c;
  c.same_bits = same_bits(g, r);
  const BoidsDesc& b = *s.forces[0].get_if<BoidsDesc>();
  EXPECT_EQ(g.id, q.id);
  for (std::size_t i = 0; i < g.id.size() && g.id == q.id; ++i) {
    double d2 = 0.0;
    const double dx[3] = {g.x[i] - q.x[i], g.y[i] - q.y[i], g.z[i] - q.z[i]};
    for (int a = 0; a < 3; ++a) {
      double d = dx[a];
      if (b.boundary == FlockBoundary::Periodic && a < b.dimensions) {
        const double len = b.box_max[a] - b.box_min[a];
        d -= len * std::round(d / len);
      }
      d2 += d * d;
    }
    c.plain_position = std::max(c.plain_position, std::sqrt(d2));
  }
  return c;
}

// Boids over a halo: the same bits as one rank over 100 steps (so the
// polarisation history is one rank's exactly), for Reynolds' rules in a
// periodic box (of many cells an axis, and of two), in a walled and a
// periodic 2D box, and for Couzin's zones in open space (whose heading
// errors are drawn by agent id); the first accelerations are the
// one-process kernel's to rounding. Later, against one process without MPI
// (another summation order), the flocks' chaos amplifies rounding:
// reported, not bounded.
TEST(Distributed, BoidsHaveOneRanksBitsOnAnyNumberOfRanks) {
  SceneDesc reynolds = load_scene(std::string(PARTIX_SCENES) + "/flock.toml");
  {
    auto* b = reynolds.forces[0].get_if<BoidsDesc>();
    auto* g = reynolds.generators[0].get_if<UniformBoxDesc>();
    b->box_max = {8.0, 8.0, 8.0};  // flock.toml's density, 4000 agents
    g->max = b->box_max;
    g->count = 4000;
  }
  SceneDesc walls = load_scene(std::string(PARTIX_SCENES) + "/flock2d.toml");
  {
    auto* b = walls.forces[0].get_if<BoidsDesc>();
    auto* g = walls.generators[0].get_if<UniformBoxDesc>();
    b->boundary = FlockBoundary::Walls;
    b->box_max = {32.0, 32.0, 0.0};  // flock2d.toml's density, 2000 agents, soft walls
    g->max = b->box_max;
    g->count = 2000;
    walls.name += " in walls";
  }
  SceneDesc plane = load_scene(std::string(PARTIX_SCENES) + "/flock2d.toml");
  {
    auto* b = plane.forces[0].get_if<BoidsDesc>();
    auto* g = plane.generators[0].get_if<UniformBoxDesc>();
    b->box_max = {32.0, 32.0, 0.0};  // flock2d.toml's density, 2000 agents, periodic
    g->max = b->box_max;
    g->count = 2000;
    plane.name += " (periodic, 2000 agents)";
  }
  SceneDesc small = reynolds;  // 2.5 radii a side: two cells an axis, both images of each
  {
    auto* b = small.forces[0].get_if<BoidsDesc>();
    auto* g = small.generators[0].get_if<UniformBoxDesc>();
    b->box_max = {2.5, 2.5, 2.5};
    g->max = b->box_max;
    g->count = 120;
    small.name += " in a box of 2.5 radii";
  }
  const SceneDesc zones = load_scene(std::string(PARTIX_SCENES) + "/mill.toml");
  const SceneDesc* scenes[] = {&reynolds, &walls, &plane, &small, &zones};
  for (const SceneDesc* s : scenes) {
    const FlockComparison c = compare_flock(*s, 100);
    const bool bits = shared(c.same_bits ? 1.0 : 0.0) == 1.0;
    const double pol = shared(c.polarisation), plain = shared(c.plain_polarisation), pos = shared(c.plain_position);
    const double first = shared(c.first_accel);
    if (world_rank() == 0)
      std::printf(
          "%s on %d ranks, 100 steps: %s as one rank (polarisation within %.3g); against one process "
          "without MPI: first accelerations within %.3g, polarisation within %.3g, agents within %.3g; %.3g bytes "
          "exchanged in the last step\n",
          s->name.c_str(), world_size(), bits ? "the same bits" : "NOT the same bits", pol, first, plain, pos,
          c.halo_bytes);
    EXPECT_LE(first, 1e-12) << s->name << ": the first accelerations against one process";
    EXPECT_TRUE(bits) << s->name;
    EXPECT_EQ(pol, 0.0) << s->name;
  }
}

// The same scene on the same ranks: the same bits.
TEST(Distributed, SameBitsTwice) {
  const SceneDesc s = galaxy(3000, 500, 1500);
  auto run = [&] {
    DistributedSystem ds(s, MPI_COMM_WORLD);
    for (int k = 0; k < 10; ++k) ds.step();
    return ds.gather();
  };
  const GatheredParticles a = run(), b = run();
  EXPECT_TRUE(shared(world_rank() == 0 ? same_bits(a, b) : 1));
}

// A disk galaxy's work is concentrated in its centre; balanced by the
// measured interactions, no rank does more than 1.2 times the mean.
TEST(Distributed, DiskGalaxyWorkIsBalanced) {
  DistributedSystem ds(galaxy(12000, 2000, 6000), MPI_COMM_WORLD);
  double worst = 0.0;
  for (int k = 0; k < 5; ++k) {
    ds.step();
    if (k > 0) worst = std::max(worst, ds.stats().work_balance);  // step 0 balanced particle counts
  }
  const DomainStats st = ds.stats();
  if (world_rank() == 0)
    std::printf(
        "disk galaxy N = 20000 on %d ranks: work max / mean %.3f (worst of steps 2-5 %.3f), particles %llu to "
        "%llu, %.3g bytes exchanged a step\n",
        st.ranks, st.work_balance, worst, static_cast<unsigned long long>(st.min_particles),
        static_cast<unsigned long long>(st.max_particles), st.exchange_bytes);
  EXPECT_LT(worst, 1.2);
}

}  // namespace
}  // namespace partix
