// Bad input in the keys of the adaptive and implicit methods and the cloth
// generator: type, range, unknown keys, file:line in the message.
#include <gtest/gtest.h>

#include "partix/partix_scene.hpp"

namespace partix {
namespace {

std::string error_of(const std::string& text) {
  try {
    build_system(parse_scene(text, "bad.toml", {}));
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

#define EXPECT_HAS(msg, part) EXPECT_NE((msg).find(part), std::string::npos) << "message: " << (msg)

TEST(IntegratorSceneErrors, AdaptiveKeys) {
  const std::string head = "[simulation]\nintegrator = \"dopri5\"\n[simulation.adaptive]\n";
  EXPECT_HAS(error_of(head + "rtol = 0\n"),
             "bad.toml:4:8: key 'simulation.adaptive.rtol': expected a number in (0, 1), got 0");
  EXPECT_HAS(error_of(head + "rtol = \"tight\"\n"), "'simulation.adaptive.rtol': expected a number");
  EXPECT_HAS(error_of(head + "atol = -1e-9\n"), "'simulation.adaptive.atol': expected a number >= 0");
  EXPECT_HAS(error_of(head + "controller = \"pid\"\n"),
             "'simulation.adaptive.controller': expected one of \"pi\", \"integral\"");
  EXPECT_HAS(error_of(head + "safety = 1.5\n"), "'simulation.adaptive.safety': expected a number in (0, 1]");
  EXPECT_HAS(error_of(head + "factor_min = 1\n"), "'simulation.adaptive.factor_min'");
  EXPECT_HAS(error_of(head + "factor_max = 0.5\n"), "'simulation.adaptive.factor_max': expected a number > 1");
  EXPECT_HAS(error_of(head + "max_rejections = 0\n"), "'simulation.adaptive.max_rejections'");
  EXPECT_HAS(error_of(head + "base = \"dopri5\"\n"),
             "'simulation.adaptive.base': expected one of \"backward-euler\", \"blanes-moan6\", \"boris\", "
             "\"euler\"");
  EXPECT_HAS(error_of(head + "richardson = 1\n"), "'simulation.adaptive.richardson': expected true or false");
  EXPECT_HAS(error_of(head + "tolerance = 1e-6\n"),
             "bad.toml:4:13: key 'simulation.adaptive.tolerance': unknown key (known keys here: atol, base");
  EXPECT_EQ(error_of(head + "rtol = 1e-10\natol = 1e-12\ncontroller = \"integral\"\nbase = \"leapfrog\"\n"), "");
}

TEST(IntegratorSceneErrors, ImplicitKeys) {
  const std::string head = "[simulation]\nintegrator = \"backward-euler\"\n[simulation.implicit]\n";
  EXPECT_HAS(error_of(head + "newton = \"exact\"\n"),
             "bad.toml:4:10: key 'simulation.implicit.newton': expected one of \"linearised\", \"full\"");
  EXPECT_HAS(error_of(head + "newton_tol = 0\n"), "'simulation.implicit.newton_tol': expected a number in (0, 1)");
  EXPECT_HAS(error_of(head + "newton_max_iterations = 0\n"), "'simulation.implicit.newton_max_iterations'");
  EXPECT_HAS(error_of(head + "cg_tol = 2\n"), "'simulation.implicit.cg_tol'");
  EXPECT_HAS(error_of(head + "cg_max_iterations = -1\n"), "'simulation.implicit.cg_max_iterations'");
  EXPECT_HAS(error_of(head + "cg_max_iterations = 2.5\n"), "expected an integer");
  EXPECT_HAS(error_of(head + "preconditioner = \"ilu\"\n"), "'simulation.implicit.preconditioner': unknown key");
  EXPECT_EQ(error_of(head + "newton = \"full\"\nnewton_tol = 1e-9\ncg_tol = 1e-10\n"), "");
}

TEST(IntegratorSceneErrors, ClothKeys) {
  const std::string head = "[[generators]]\ntype = \"cloth\"\n";
  EXPECT_HAS(error_of(head + "count = 1\n"), "bad.toml:3:9: key 'generators[0].count'");
  EXPECT_HAS(error_of(head + "size = -1\n"), "'generators[0].size': expected a number > 0");
  EXPECT_HAS(error_of(head + "stiffness = 0\n"), "'generators[0].stiffness': expected a number > 0");
  EXPECT_HAS(error_of(head + "bend_stiffness = -1\n"), "'generators[0].bend_stiffness': expected a number >= 0");
  EXPECT_HAS(error_of(head + "pin_corners = \"yes\"\n"), "expected true or false");
  EXPECT_HAS(error_of(head + "pin_edge = true\n"), "'generators[0].pin_edge': unknown key");
  EXPECT_HAS(error_of("[[generators]]\ntype = \"sheet\"\n"),
             "expected one of \"cloth\", \"crowd\", \"disk_galaxy\", \"file\", \"fluid_block\", \"galaxy_pair\", "
             "\"grain_lattice\", "
             "\"orbit\", "
             "\"plummer\", "
             "\"rope\"");
  // Springs after a cloth index the cloth's particles: 4 of a 2x2 cloth.
  EXPECT_HAS(error_of(head + "count = 2\n[[forces]]\ntype = \"springs\"\nstiffness = 1\npairs = [[0, 4]]\n"),
             "of the 4 the scene places");
}

TEST(IntegratorSceneErrors, ShippedScenesAreValid) {
  for (const char* name : {"stiff_chain", "cloth"}) {
    const SceneDesc s = load_scene(std::string(PARTIX_SCENES) + "/" + name + ".toml");
    EXPECT_EQ(s.system.integrator, "backward-euler") << name;
    EXPECT_NO_THROW(build_system(s)) << name;
  }
}

TEST(IntegratorSceneErrors, BlockKeysAndKernels) {
  const std::string head = "[simulation]\nintegrator = \"block-leapfrog\"\n";
  const std::string gravity = "[[forces]]\ntype = \"gravity\"\nsoftening = 0.01\n";
  EXPECT_HAS(error_of(head + "[simulation.block]\neta = 0\n" + gravity),
             "bad.toml:4:7: key 'simulation.block.eta': expected a number > 0, got 0");
  EXPECT_HAS(error_of(head + "[simulation.block]\nmax_level = 31\n" + gravity), "'simulation.block.max_level'");
  EXPECT_HAS(error_of(head + "[simulation.block]\nlength = -1\n" + gravity), "'simulation.block.length'");
  EXPECT_HAS(error_of(head + "[simulation.block]\nsteps = 3\n" + gravity), "simulation.block.steps");
  EXPECT_HAS(error_of(head + "[[forces]]\ntype = \"gravity\"\nsoftening = 0\n"),
             "softening as its length: expected softening > 0, or simulation.block.length > 0");
  EXPECT_EQ(error_of(head + "[simulation.block]\nlength = 0.01\n[[forces]]\ntype = \"gravity\"\nsoftening = 0\n"), "");
  EXPECT_HAS(error_of(head + gravity + "[[forces]]\ntype = \"drag\"\nlinear = 0.1\n"),
             "bad.toml:7:8: key 'forces[1].type': simulation.integrator = \"block-leapfrog\" evaluates the forces on a "
             "subset of particles at a time, which only gravity can: expected type = \"gravity\", got \"drag\"");
}

}  // namespace
}  // namespace partix
