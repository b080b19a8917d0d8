// Checkpoints: every shipped scene run 2k steps straight gives the same bits
// as k steps, a checkpoint, a fresh system restored from it, k more.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>

#include "../bench/granular_packing.hpp"
#include "cli_util.hpp"
#include "partix/partix_scene.hpp"
#include "scene_shrink.hpp"

namespace partix::test {
namespace {

// Every allocated attribute, every row (the spinning state too), bitwise.
void expect_same_store(const ParticleStore& a, const ParticleStore& b, const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  ASSERT_EQ(a.attributes(), b.attributes()) << what;
  EXPECT_EQ(a.next_id(), b.next_id()) << what;
  for (Attr at : a.attributes()) {
    const std::size_t w = static_cast<std::size_t>(attr_info(at).bytes_per_component());
    const auto* pa = reinterpret_cast<const std::uint8_t*>(a.flags(at));
    const auto* pb = reinterpret_cast<const std::uint8_t*>(b.flags(at));
    for (int r = 0; r < a.rows(at); ++r)
      EXPECT_EQ(std::memcmp(pa + static_cast<std::size_t>(r) * a.stride() * w,
                            pb + static_cast<std::size_t>(r) * b.stride() * w, a.size() * w),
                0)
          << what << ": attribute " << attr_info(at).name << " row " << r;
  }
}

void expect_same_diagnostics(const Diagnostics& a, const Diagnostics& b, const std::string& what) {
  EXPECT_EQ(a.step, b.step) << what;
  EXPECT_EQ(a.time, b.time) << what;
  EXPECT_EQ(a.kinetic, b.kinetic) << what;
  EXPECT_EQ(a.potential, b.potential) << what;
  ASSERT_EQ(a.extra.size(), b.extra.size()) << what;
  for (std::size_t k = 0; k < a.extra.size(); ++k) EXPECT_EQ(a.extra[k].second, b.extra[k].second) << what;
}

using Factory = std::function<std::unique_ptr<System>()>;

void expect_resumes_exactly(const Factory& make, std::int64_t half, const std::string& what) {
  const fs::path path = scratch("resume.ckpt.h5");
  auto straight = make();
  for (std::int64_t k = 0; k < 2 * half; ++k) straight->step();
  auto first = make();
  for (std::int64_t k = 0; k < half; ++k) first->step();
  write_checkpoint(*first, {.scene_path = what, .steps = 2 * half}, path.string());
  auto resumed = make();
  read_checkpoint(*resumed, path.string());
  expect_same_store(first->store(), resumed->store(), what + " (restored)");
  for (std::int64_t k = 0; k < half; ++k) resumed->step();
  EXPECT_EQ(resumed->step_index(), 2 * half) << what;
  EXPECT_EQ(resumed->dt(), straight->dt()) << what;
  expect_same_store(straight->store(), resumed->store(), what);
  expect_same_diagnostics(straight->diagnostics(), resumed->diagnostics(), what);
}

void expect_resumes_exactly(const SceneDesc& s, std::int64_t half, const std::string& what) {
  expect_resumes_exactly([&] { return build_system(s); }, half, what);
}

TEST(Checkpoint, EverySceneResumesWithTheSameBits) {
  for (const std::string& f : scene_files()) {
    SceneDesc s = load_scene(f);
    shrink(s);
    const std::int64_t half = std::max<std::int64_t>(
        1, std::min<std::int64_t>(s.steps, s.generators.empty() ? kFixedSteps : kGeneratedSteps) / 2);
    expect_resumes_exactly(s, half, f);
  }
}

// Integrators that carry a state between steps (the adaptive controllers'
// step size and error history, implicit ones' guesses), mid-run.
TEST(Checkpoint, EveryIntegratorResumesWithTheSameBits) {
  for (std::string_view name : integrator_names()) {
    SceneDesc s = load_scene(std::string(PARTIX_SCENES) + "/kepler.toml");
    s.system.integrator = std::string(name);
    if (is_adaptive_integrator(name)) s.system.integrator_options.adaptive.rtol = 1e-9;
    expect_resumes_exactly(s, 37, "kepler with " + std::string(name));
  }
}

// Springs renumbered by culling (a cloth hanging from two corners whose
// free edge falls out of the box: structural, shear and bend springs), and emitters with an implicit method (the
// store's capacity grows as particles come: sums over its blocks must see the same capacity).
TEST(Checkpoint, CulledSpringsAndGrowingStoresResumeExactly) {
  const SceneDesc rope = parse_scene(R"(
[simulation]
dt = 0.001
[cull]
bounds_min = [-1, -1, -0.4]
bounds_max = [2, 2, 1]
[[forces]]
type = "uniform"
[[generators]]
type = "cloth"
count = 6
)",
                                     "cloth.toml");
  auto probe = build_system(rope);
  for (int k = 0; k < 320; ++k) probe->step();
  ASSERT_GT(probe->culled(), 0u);
  const auto* springs = dynamic_cast<const Springs*>(probe->kernels()[0].get());
  ASSERT_NE(springs, nullptr);
  ASSERT_GT(springs->springs().size(), 4u);  // some left, renumbered
  expect_resumes_exactly(rope, 320, "culled cloth");
  SceneDesc fountain = load_scene(std::string(PARTIX_SCENES) + "/fountain.toml");
  fountain.system.integrator = "backward-euler";
  expect_resumes_exactly(fountain, 60, "fountain with backward-euler");
}

// A dense granular packing (about 7 contacts a grain from the start, a
// Verlet list with a skin): the contact histories and the list built at
// the last rebuild come back as they were.
TEST(Checkpoint, GranularContactsAndVerletListResumeExactly) {
  const bench::Packing p = bench::bcc_packing(2000);
  auto probe = bench::packing_system(p, 0);
  probe->step();
  ASSERT_GT(static_cast<const Granular&>(*probe->kernels()[0]).contact_count(), 5000u);
  expect_resumes_exactly([&] { return bench::packing_system(p, 0); }, 40, "granular packing");
}

// A restore into a system of another scene is refused with the reason.
TEST(Checkpoint, AnotherScenesCheckpointIsRefused) {
  const fs::path path = scratch("other.ckpt.h5");
  SceneDesc a = load_scene(std::string(PARTIX_SCENES) + "/kepler.toml");
  auto sys = build_system(a);
  sys->step();
  write_checkpoint(*sys, {}, path.string());
  SceneDesc b = load_scene(std::string(PARTIX_SCENES) + "/kepler.toml");
  b.system.integrator = "rk4";
  auto other = build_system(b);
  try {
    read_checkpoint(*other, path.string());
    ADD_FAILURE() << "accepted";
  } catch (const SceneError& e) {
    EXPECT_HAS(std::string(e.what()), "integrator leapfrog, this scene uses rk4");
  }
  std::ofstream(scratch("junk.h5")) << "not hdf5";
  EXPECT_THROW(read_checkpoint(*other, scratch("junk.h5").string()), SceneError);
  EXPECT_THROW(read_checkpoint_run(scratch("junk.h5").string()), SceneError);
}

}  // namespace
}  // namespace partix::test
