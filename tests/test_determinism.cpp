#include <gtest/gtest.h>

#include <oneapi/tbb/task_arena.h>

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "scene_shrink.hpp"
#include "test_util.hpp"

namespace partix {
namespace {

std::uint64_t run_hash(SceneDesc s, int threads, int steps) {
  s.system.threads = threads;
  auto sys = build_system(s);
  for (int k = 0; k < steps; ++k) sys->step();
  return test::state_hash(sys->store());
}

// Every shipped scene gives the same bits with 1, 2 and more threads than
// cores.
TEST(Determinism, EverySceneSameBitsAcrossThreadCounts) {
  const auto files = scene_files();
  ASSERT_GE(files.size(), 4u);
  for (const std::string& f : files) {
    SceneDesc s = load_scene(f);
    shrink(s);
    const int steps =
        static_cast<int>(std::min<std::int64_t>(s.steps, s.generators.empty() ? kFixedSteps : kGeneratedSteps));
    const std::uint64_t h1 = run_hash(s, 1, steps);
    EXPECT_EQ(run_hash(s, 2, steps), h1) << f;
    EXPECT_EQ(run_hash(s, 5, steps), h1) << f;
  }
}

// diagnostics.csv as the CLI writes it (its cadence, the last step too).
std::string diagnostics_text(SceneDesc s, int threads, int steps) {
  s.system.threads = threads;
  auto sys = build_system(s);
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("partix_diag_" + std::to_string(::getpid()) + "_" + std::to_string(threads) + ".csv"))
                               .string();
  {
    DiagnosticsWriter w(path);
    const std::int64_t every = std::max<std::int64_t>(1, std::min<std::int64_t>(s.output.diagnostics_every, 5));
    sys->add_observer([&](System& x) {
      if (x.step_index() % every == 0 || x.step_index() == steps) w.write(x.diagnostics());
    });
    sys->observe_now();
    for (int k = 0; k < steps; ++k) sys->step();
    w.close();
  }
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  std::filesystem::remove(path);
  return ss.str();
}

// Every shipped scene's diagnostics.csv, byte for byte: twice with 2
// threads (run to run), once with 1 and once with 3 (more than the cores).
TEST(Determinism, EverySceneSameDiagnosticsBytes) {
  for (const std::string& f : scene_files()) {
    SceneDesc s = load_scene(f);
    shrink(s);
    const int steps = static_cast<int>(std::min<std::int64_t>(
        s.steps, s.generators.empty() ? kFixedSteps / 2 : std::max<std::int64_t>(kGeneratedSteps / 2, 3)));
    const std::string two = diagnostics_text(s, 2, steps);
    ASSERT_GT(std::count(two.begin(), two.end(), '\n'), 2) << f;
    EXPECT_EQ(diagnostics_text(s, 2, steps), two) << f;
    EXPECT_EQ(diagnostics_text(s, 1, steps), two) << f;
    EXPECT_EQ(diagnostics_text(s, 3, steps), two) << f;
  }
}

// Large enough that every kernel splits into many tasks; compared exactly
// after every step, through a host-supplied arena.
TEST(Determinism, LockstepOneVersusManyThreadsEveryStep) {
  SceneDesc s;
  s.system.dt = 1e-3;
  s.system.integrator = "rk4";
  s.generators.push_back(RopeDesc{.count = 30000, .end = {30, 0, 0}, .stiffness = 100.0, .damping = 0.1});
  s.forces.push_back(UniformFieldDesc{});
  s.forces.push_back(DragDesc{.linear = 0.01, .quadratic = 0.01});
  s.forces.push_back(CentralAttractorDesc{.gm = 3.0, .center = {10, 0, -2}, .softening = 0.1});
  s.emitters.push_back(EmitterDesc{.rate = 2e6,
                                   .shape = BoxShape{.min = {-1, -1, -1}, .max = {1, 1, 1}},
                                   .cone_angle = 90,
                                   .lifetime = 0.01,
                                   .lifetime_spread = 0.005});
  s.colliders.push_back(PlaneDesc{.point = {0, 0, -0.5}, .restitution = 0.7, .friction = 0.1});
  oneapi::tbb::task_arena one(1), many(4);
  auto a = build_system(s), b = build_system(s);
  a->set_arena(&one);
  b->set_arena(&many);
  for (int k = 0; k < 40; ++k) {
    a->step();
    b->step();
    ASSERT_EQ(test::state_hash(a->store()), test::state_hash(b->store())) << "step " << k;
    const Diagnostics da = a->diagnostics(), db = b->diagnostics();
    ASSERT_EQ(da.energy(), db.energy());
    ASSERT_EQ(da.angular_momentum, db.angular_momentum);
  }
  EXPECT_GT(a->culled(), 0u);
}

}  // namespace
}  // namespace partix
