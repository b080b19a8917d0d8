// The README's embedding example, kept compiling and correct as a test.
#include <gtest/gtest.h>

#include <cmath>

// README-BEGIN hello
#include <partix/partix.hpp>

double hello_partix() {
  partix::SceneDesc scene;
  scene.system.dt = 1e-3;
  scene.system.integrator = "leapfrog";
  scene.forces.push_back(partix::CentralAttractorDesc{.gm = 1.0});
  scene.generators.push_back(partix::OrbitDesc{.semi_major_axis = 1.0, .eccentricity = 0.5});
  auto sys = partix::build_system(scene);
  const double e0 = sys->diagnostics().energy();
  for (int k = 0; k < 6283; ++k) sys->step();  // one orbit
  return std::abs(sys->diagnostics().energy() - e0) / std::abs(e0);
}
// README-END hello

TEST(Hello, ReadmeExampleConservesEnergy) { EXPECT_LT(hello_partix(), 1e-5); }
