// Embedding partix: a scene built in C++ (no file), stepped inside the
// host's own TBB arena, with one diagnostic printed.
#include <oneapi/tbb/task_arena.h>

#include <cmath>
#include <cstdio>
#include <partix/partix.hpp>

int main() {
  partix::SceneDesc scene;
  scene.system.dt = 2e-4;
  scene.system.integrator = "leapfrog";
  scene.system.uniform_mass = 0.05;
  scene.generators.push_back(partix::RopeDesc{.count = 40, .end = {2.0, 0.0, 0.0}, .stiffness = 2000.0});
  scene.forces.push_back(partix::UniformFieldDesc{.g = {0.0, 0.0, -9.81}});

  auto sys = partix::build_system(scene);
  oneapi::tbb::task_arena host_threads(2);  // the host owns its threads
  sys->set_arena(&host_threads);
  const double e0 = sys->diagnostics().energy();
  for (int k = 0; k < 5000; ++k) sys->step();
  const partix::Diagnostics d = sys->diagnostics();
  std::printf("rope: t = %.3f, n = %zu, energy %.6f -> %.6f (damped springs dissipate)\n", d.time, d.n, e0, d.energy());
  // The rope fell: its free end is below the pin, and energy did not grow.
  // A view reads the store without knowing its layout.
  const auto x = sys->store().positions();
  const double z_end = x(x.size() - 1, 2);
  return (z_end < -0.5 && d.energy() <= e0 && std::isfinite(d.energy())) ? 0 : 1;
}
