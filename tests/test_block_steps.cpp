// Block time steps (block-leapfrog): leapfrog's bits when every particle
// shares a bin, the bins GADGET's criterion asks for, subsets of targets
// evaluated exactly as in a full evaluation, a galaxy integrated more
// accurately than with one shared step at more work, the same bits on 1
// and 2 threads and across a checkpoint (bad scenes:
// test_integrator_scene_errors.cpp).
#include <gtest/gtest.h>
#include <oneapi/tbb/task_arena.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>

#include "partix/forces/uniform_field.hpp"
#include "partix/integrate/block_leapfrog.hpp"
#include "partix/integrate/stability.hpp"
#include "partix/partix_scene.hpp"
#include "test_util.hpp"

namespace partix {
namespace {

using test::kReduced;

// scenes/galaxy.toml at N = disk + bulge + halo.
SceneDesc galaxy(std::int64_t disk, std::int64_t bulge, std::int64_t halo) {
  SceneDesc s = load_scene(std::string(PARTIX_SCENES) + "/galaxy.toml");
  auto* g = s.generators[0].get_if<DiskGalaxyDesc>();
  g->disk_count = disk, g->bulge.count = bulge, g->halo.count = halo;
  return s;
}

SceneDesc block(SceneDesc s, double dt, double eta, int max_level = 16) {
  s.system.integrator = "block-leapfrog";
  s.system.dt = dt;
  s.system.integrator_options.block.eta = eta;
  s.system.integrator_options.block.max_level = max_level;
  return s;
}

std::uint64_t run(const SceneDesc& s, int steps) {
  auto sys = build_system(s);
  for (int k = 0; k < steps; ++k) sys->step();
  return test::state_hash(sys->store());
}

TEST(BlockSteps, OneSharedBinIsLeapfrog) {
  SceneDesc lf = galaxy(600, 100, 300);
  // eta so large that every particle keeps dt: leapfrog at dt.
  lf.system.dt = 0.02;
  EXPECT_EQ(run(block(lf, 0.02, 1e9), 10), run(lf, 10));
  // eta so small that every particle sits in the deepest bin, 3: leapfrog at
  // dt / 8, eight times as many steps.
  lf.system.dt = 0.0025;
  EXPECT_EQ(run(block(lf, 0.02, 1e-12, 3), 5), run(lf, 40));
}

TEST(BlockSteps, BinsAreTheCriterionsPowersOfTwo) {
  const BlockLeapfrog m({.eta = 0.025, .length = 0.02, .max_level = 10});
  const double dt = 0.1;
  for (double a : {1e-3, 0.05, 0.1, 0.5, 1.0, 3.7, 10.0, 123.0, 1e4, 1e9}) {
    const double h = std::sqrt(2.0 * 0.025 * 0.02 / a);
    const int b = m.level_for(a, dt);
    if (b == 0) {
      EXPECT_GE(h, dt) << a;
    } else if (b == 10) {
      EXPECT_LT(h, std::ldexp(dt, -9)) << a;  // held at the deepest bin
    } else {
      EXPECT_LE(std::ldexp(dt, -b), h) << a;        // short enough
      EXPECT_GT(std::ldexp(dt, -(b - 1)), h) << a;  // and the longest such
    }
  }
  EXPECT_EQ(m.level_for(0.0, dt), 0);
  EXPECT_EQ(m.level_for(std::numeric_limits<double>::quiet_NaN(), dt), 0);
  EXPECT_EQ(BlockLeapfrog({.length = 0.0}).level_for(1e9, dt), 0);  // no length: no criterion
}

// The rows a block step asks for are the bits a full evaluation gives them,
// for the tree (same group walks, same lists) and for direct summation; the
// other rows are left alone.
TEST(BlockSteps, SubsetsAreTheRowsOfAFullEvaluation) {
  for (GravitySolver solver : {GravitySolver::BarnesHut, GravitySolver::Direct})
    for (GravityPrecision p : {GravityPrecision::Double, GravityPrecision::Mixed}) {
      SceneDesc s = galaxy(1500, 250, 750);
      auto* g = s.forces[0].get_if<GravityDesc>();
      g->solver = solver, g->precision = p;
      auto sys = build_system(s);
      const ParticleStore& st = sys->store();
      const std::size_t len = st.vec_len(), stride = st.stride();
      std::vector<double> full(len), part(len, -7.0);
      const double* x = st.vec(Attr::Position);
      const double* v = st.vec(Attr::Velocity);
      sys->accelerations(x, v, 0.0, full.data());
      std::vector<std::uint32_t> active;
      for (std::uint32_t i = 3; i < st.size(); i += 7) active.push_back(i);
      sys->accelerations_of(x, v, 0.0, part.data(), len, active);
      std::size_t next = 0;
      for (std::uint32_t i = 0; i < st.size(); ++i) {
        const bool on = next < active.size() && active[next] == i;
        next += on;
        for (int c = 0; c < 3; ++c)
          if (on)
            ASSERT_EQ(part[c * stride + i], full[c * stride + i]) << i;
          else
            ASSERT_EQ(part[c * stride + i], -7.0) << i;
      }
    }
}

struct EnergyRun {
  double max_error = 0.0;  // max |E - E0| / |E0| over the diagnostics rows
  double accelerations_per_time = 0.0;
};

EnergyRun energy_run(const SceneDesc& s, int steps) {
  auto sys = build_system(s);
  const double e0 = sys->diagnostics().energy();
  EnergyRun r;
  const std::int64_t before = sys->counters().particle_evaluations;
  for (int k = 0; k < steps; ++k) {
    sys->step();
    r.max_error = std::max(r.max_error, std::abs(sys->diagnostics().energy() / e0 - 1.0));
  }
  const std::int64_t blocks = sys->counters().particle_evaluations - before;
  // A shared step evaluates every particle once a step.
  const double evaluated =
      blocks > 0 ? static_cast<double>(blocks) : static_cast<double>(steps) * static_cast<double>(sys->store().size());
  r.accelerations_per_time = evaluated / sys->time();
  return r;
}

// The galaxy with exact (direct) forces, so that the energy error is the
// integrator's: block steps from dt = 0.04 at eta = 0.005 against one
// shared step. They beat a shared step of 0.01 in both accuracy and work,
// and reach the accuracy of a shared step at their own smallest step
// (0.005) only where the tree's force error sets the floor (the scene's
// Barnes-Hut): with exact forces the particles in the long bins keep a
// larger error (see the README, "Block time steps").
TEST(BlockSteps, GalaxyIsMoreAccurateThanOneSharedStepAtLessWork) {
  // Sanitizer builds take N = 1,000 (direct summation under TSan is ~100x
  // slower); there the inequalities hold too: 6.5e-5 against 1.7e-4, an
  // acceleration ratio of 0.70.
  const std::int64_t n = kReduced ? 1000 : 3000;  // disk : bulge : halo = 6 : 1 : 3
  SceneDesc s = galaxy(6 * n / 10, n / 10, 3 * n / 10);
  s.forces[0].get_if<GravityDesc>()->solver = GravitySolver::Direct;
  // 4 time units in every build: over one, the shared step's error has not
  // grown past the block run's yet (1.1e-5 against 1.6e-5 at N = 3,000).
  const double T = 4.0;
  const EnergyRun b = energy_run(block(s, 0.04, 0.005), static_cast<int>(std::lround(T / 0.04)));
  s.system.dt = 0.01;
  const EnergyRun shared = energy_run(s, static_cast<int>(std::lround(T / 0.01)));
  // The shared step at the block run's smallest, for the record: more
  // accurate than both (the long bins' error dominates), at 3x the work.
  s.system.dt = 0.005;
  const EnergyRun fine = kReduced ? EnergyRun{} : energy_run(s, static_cast<int>(std::lround(T / 0.005)));
  std::printf(
      "galaxy N = %lld, direct, T = %g: block (dt 0.04, eta 0.005) max |dE/E| %.3g at %.4g accelerations per "
      "unit time; shared dt = 0.01: %.3g at %.4g; shared dt = 0.005: %.3g at %.4g\n",
      static_cast<long long>(n), T, b.max_error, b.accelerations_per_time, shared.max_error,
      shared.accelerations_per_time, fine.max_error, fine.accelerations_per_time);
  EXPECT_LT(b.max_error, shared.max_error);
  EXPECT_LT(b.accelerations_per_time, 0.75 * shared.accelerations_per_time);
}

TEST(BlockSteps, SameBitsOnOneAndTwoThreads) {
  const SceneDesc s = block(galaxy(1200, 200, 600), 0.08, 0.005);
  auto one = [&](int threads) {
    oneapi::tbb::task_arena arena(threads);
    std::uint64_t h = 0;
    arena.execute([&] { h = run(s, kReduced ? 3 : 10); });
    return h;
  };
  EXPECT_EQ(one(1), one(2));
}

// Bins are chosen afresh from the accelerations at each step's start, so a
// checkpoint between steps resumes the same run.
TEST(BlockSteps, ResumesFromACheckpointWithTheSameBits) {
  const SceneDesc s = block(galaxy(900, 150, 450), 0.08, 0.005);
  auto straight = build_system(s);
  for (int k = 0; k < 6; ++k) straight->step();
  auto first = build_system(s);
  for (int k = 0; k < 3; ++k) first->step();
  const std::string path = (std::filesystem::temp_directory_path() / "partix_block_resume.h5").string();
  write_checkpoint(*first, {.scene_path = "block", .steps = 6}, path);
  auto resumed = build_system(s);
  read_checkpoint(*resumed, path);
  for (int k = 0; k < 3; ++k) resumed->step();
  EXPECT_EQ(test::state_hash(resumed->store()), test::state_hash(straight->store()));
  std::filesystem::remove(path);
}

// The stability advisor bounds the longest step, dt, by leapfrog's limit.
TEST(BlockSteps, StabilityLimitIsLeapfrogsForTheLongestStep) {
  IntegratorOptions o;
  o.block = {.eta = 0.005, .length = 0.02};
  EXPECT_EQ(oscillator_stability_limit("block-leapfrog", o), oscillator_stability_limit("leapfrog"));
  EXPECT_NEAR(oscillator_stability_limit("block-leapfrog", o), 2.0, 0.05);
}

// A kernel that cannot restrict itself to targets is refused when the
// system is built (a C++ host's too), not when a bin first splits; so is a
// kernel with torques. Without a length there is no criterion: every
// particle takes dt, which any kernel serves.
TEST(BlockSteps, KernelsWithoutSubsetsAreRefusedWhenTheyWouldNeedThem) {
  auto sys = build_system(block(galaxy(300, 50, 150), 0.04, 0.005));
  EXPECT_THROW(sys->add_kernel(std::make_unique<UniformField>(UniformFieldDesc{})), SceneError);
  SceneDesc cloth = load_scene(std::string(PARTIX_SCENES) + "/rope.toml");
  cloth.system.integrator = "block-leapfrog";
  EXPECT_NO_THROW(build_system(cloth));  // no gravity, no length: leapfrog
  cloth.system.integrator_options.block.length = 0.1;
  EXPECT_THROW(build_system(cloth), SceneError);
  IntegratorOptions doubling;
  doubling.adaptive.base = "block-leapfrog";  // its sub-steps are not one fixed step to double
  EXPECT_THROW(make_integrator("doubling", doubling), std::invalid_argument);
  EXPECT_THROW(BlockLeapfrog({.eta = 0.0}), std::invalid_argument);
  EXPECT_THROW(BlockLeapfrog({.max_level = 31}), std::invalid_argument);
  EXPECT_THROW(BlockLeapfrog({.length = -1.0}), std::invalid_argument);
}

}  // namespace
}  // namespace partix
