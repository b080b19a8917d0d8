// Checks of a whole scene that the key readers cannot make.
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "commands.hpp"
#include "partix/partix_scene.hpp"

namespace partix::cli {

namespace {

std::vector<std::pair<std::string, double>> columns(const Diagnostics& d) {
  std::vector<std::pair<std::string, double>> c = {{"time", d.time},
                                                   {"kinetic", d.kinetic},
                                                   {"potential", d.potential},
                                                   {"px", d.momentum.x},
                                                   {"py", d.momentum.y},
                                                   {"pz", d.momentum.z},
                                                   {"lx", d.angular_momentum.x},
                                                   {"ly", d.angular_momentum.y},
                                                   {"lz", d.angular_momentum.z},
                                                   {"energy", d.energy()}};
  c.insert(c.end(), d.extra.begin(), d.extra.end());
  return c;
}

double column_value(const Diagnostics& d, const std::string& name) {
  for (const auto& [n, v] : columns(d))
    if (n == name) return v;
  return 0.0;
}

}  // namespace

// The first diagnostics column that is not finite, or "".
std::string nonfinite_column(const Diagnostics& d) {
  for (const auto& [name, v] : columns(d))
    if (!std::isfinite(v)) return name;
  return "";
}

// Bad input that only the whole scene shows: a run whose clock overflows,
// an initial state whose energies are not finite (velocities of 1e200,
// positions of 1e308). Refused as bad input, before anything is written.
void check_start(const std::string& path, const SceneDesc& scene, const System& sys) {
  if (scene.bodies.empty() && scene.generators.empty() && scene.emitters.empty())
    throw SceneError(path + ": the scene has no particles (no [[bodies]], [[generators]] or [[emitters]])");
  const double end = scene.system.dt * static_cast<double>(scene.steps);
  if (!scene.t_end && !std::isfinite(end))
    throw SceneError("simulation.dt = " + format_number(scene.system.dt) + " for " + std::to_string(scene.steps) +
                     " steps: the end time overflows");
  const Diagnostics d = sys.diagnostics();
  const std::string column = nonfinite_column(d);
  if (!column.empty())
    throw SceneError("the initial state's " + column + " is not finite (" + format_number(column_value(d, column)) +
                     "): velocities, masses or positions too large for double precision");
  for (const std::string& w : sys.warnings())
    std::fprintf(stderr, "partix: warning: %s: %s\n", path.c_str(), w.c_str());
}

}  // namespace partix::cli
