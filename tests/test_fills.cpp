// Per-particle attribute values from a scene's `set` tables: constants,
// cycled lists, and distributions whose samples match their moments and do
// not depend on the thread count.
#include <gtest/gtest.h>

#include <oneapi/tbb/task_arena.h>

#include <cmath>

#include "test_util.hpp"

namespace partix {
namespace {

#define EXPECT_HAS(msg, part) EXPECT_NE((msg).find(part), std::string::npos) << "message: " << (msg)

std::string error_of(const std::string& text) {
  try {
    build_system(parse_scene(text, "set.toml"));
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

const std::string kBox = "[[generators]]\ntype = \"uniform_box\"\ncount = 20000\n";

TEST(Fills, ConstantsListsAndDistributionsFromAScene) {
  auto sys = build_system(parse_scene(kBox + "set = { radius = { distribution = \"uniform\", min = 1.0, max = 2.0 }, "
                                             "mass = [1.0, 3.0] }\n"
                                             "[[bodies]]\nposition = [0, 0, 0]\nset = { radius = 0.25 }\n",
                                      "set.toml"));
  const ParticleStore& s = sys->store();
  ASSERT_TRUE(s.has(Attr::Radius) && s.has(Attr::Mass));
  EXPECT_EQ(s.scalar(Attr::Radius)[0], 0.25);  // the body (bodies come first)
  double sum = 0, sum2 = 0;
  const std::size_t n = s.size() - 1;
  for (std::size_t i = 1; i <= n; ++i) {
    const double r = s.scalar(Attr::Radius)[i];
    ASSERT_GE(r, 1.0);
    ASSERT_LT(r, 2.0);
    sum += r, sum2 += r * r;
    EXPECT_EQ(s.scalar(Attr::Mass)[i], (i - 1) % 2 == 0 ? 1.0 : 3.0);
  }
  const double mean = sum / n, var = sum2 / n - mean * mean;
  EXPECT_NEAR(mean, 1.5, 4.0 * std::sqrt(1.0 / 12.0 / n));
  EXPECT_NEAR(var, 1.0 / 12.0, 0.005);
}

TEST(Fills, NormalAndLogNormalMatchTheirMoments) {
  const std::size_t n = 200000;
  AttributeFill normal{.attr = Attr::Radius, .kind = FillKind::Normal, .a = 3.0, .b = 0.5};
  AttributeFill lognormal{.attr = Attr::Radius, .kind = FillKind::LogNormal, .a = 2.0, .b = 0.25};
  double s1 = 0, s2 = 0, l1 = 0, l2 = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double v = normal.value(7, 11, i), w = std::log(lognormal.value(7, 12, i));
    s1 += v, s2 += v * v, l1 += w, l2 += w * w;
  }
  EXPECT_NEAR(s1 / n, 3.0, 4.0 * 0.5 / std::sqrt(n));
  EXPECT_NEAR(std::sqrt(s2 / n - (s1 / n) * (s1 / n)), 0.5, 0.005);
  EXPECT_NEAR(l1 / n, std::log(2.0), 4.0 * 0.25 / std::sqrt(n));
  EXPECT_NEAR(std::sqrt(l2 / n - (l1 / n) * (l1 / n)), 0.25, 0.003);
  // A clip resamples: every value inside.
  AttributeFill clipped = normal;
  clipped.lo = 2.9, clipped.hi = 3.1;
  for (std::size_t i = 0; i < 1000; ++i) {
    const double v = clipped.value(7, 11, i);
    EXPECT_GE(v, 2.9);
    EXPECT_LE(v, 3.1);
  }
}

TEST(Fills, SameValuesWithAnyThreadCount) {
  const SceneDesc scene =
      parse_scene(kBox +
                      "set = { radius = { distribution = \"lognormal\", median = 1.0, sigma = 0.3 } }\n"
                      "[[emitters]]\nrate = 1e5\nset = { radius = { distribution = \"uniform\", "
                      "min = 0.5, max = 1.0 } }\n",
                  "set.toml");
  std::vector<double> radii[2];
  for (int t : {1, 2}) {
    oneapi::tbb::task_arena arena(t);
    auto sys = build_system(scene);
    sys->set_arena(&arena);
    sys->step();
    const ParticleStore& s = sys->store();
    radii[t - 1].assign(s.scalar(Attr::Radius), s.scalar(Attr::Radius) + s.size());
  }
  EXPECT_EQ(radii[0], radii[1]);
  EXPECT_GT(radii[0].size(), 20000u);  // the emitter added particles too
}

TEST(Fills, BadSetTablesAreRefusedWithTheKey) {
  EXPECT_HAS(
      error_of(kBox + "set = { colour = 1.0 }\n"),
      "key 'generators[0].set.colour': not an attribute a scene may set per particle (expected one of: mass, radius");
  EXPECT_HAS(error_of(kBox + "set = { radius = -1.0 }\n"),
             "key 'generators[0].set.radius': expected values > 0, got -1");
  EXPECT_HAS(error_of(kBox + "set = { radius = [] }\n"), "expected a non-empty array");
  EXPECT_HAS(error_of(kBox + "set = { radius = \"big\" }\n"), "expected a number, an array of numbers");
  EXPECT_HAS(error_of(kBox + "set = { radius = { distribution = \"uniform\", min = 2.0, max = 1.0 } }\n"),
             "key 'generators[0].set.radius.max': expected a number > 2");
  EXPECT_HAS(error_of(kBox + "set = { radius = { distribution = \"gamma\" } }\n"),
             "expected one of \"uniform\", \"normal\", \"lognormal\"");
  EXPECT_HAS(error_of(kBox + "set = { radius = { distribution = \"normal\", mean = 1.0, sd = 0.1 } }\n"),
             "needs min > 0");
  EXPECT_HAS(error_of(kBox + "set = { radius = { distribution = \"normal\", mean = 1.0, sd = 0.1, min = 5.0 } }\n"),
             "keeps less than 1% of the distribution");
  EXPECT_HAS(error_of(kBox + "set = { radius = { distribution = \"uniform\", min = 1.0, max = 2.0, mode = 1 } }\n"),
             "'generators[0].set.radius.mode': unknown key");
  EXPECT_HAS(error_of("[[bodies]]\nposition = [0, 0, 0]\nset = { radius = [1.0, 2.0] }\n"),
             "a body takes constant values");
}

}  // namespace
}  // namespace partix
