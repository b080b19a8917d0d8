// Checks of a whole scene that the key readers cannot make.
#include <cmath>
#include <string>
#include <utility>

#include "commands.hpp"
#include "partix/partix_scene.hpp"

namespace partix::cli {

// The first diagnostics column that is not finite, or "".
std::string nonfinite_column(const Diagnostics& d) {
  const std::pair<const char*, double> cols[] = {{"time", d.time},
                                                 {"kinetic", d.kinetic},
                                                 {"potential", d.potential},
                                                 {"px", d.momentum.x},
                                                 {"py", d.momentum.y},
                                                 {"pz", d.momentum.z},
                                                 {"lx", d.angular_momentum.x},
                                                 {"ly", d.angular_momentum.y},
                                                 {"lz", d.angular_momentum.z},
                                                 {"energy", d.energy()}};
  for (const auto& [name, v] : cols)
    if (!std::isfinite(v)) return name;
  for (const auto& [name, v] : d.extra)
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
  if (!std::isfinite(end))
    throw SceneError("simulation.dt = " + format_number(scene.system.dt) + " for " + std::to_string(scene.steps) +
                     " steps: the end time overflows");
  if (scene.steps > 0 && scene.system.dt < std::abs(end) * 1e-16)
    throw SceneError("simulation.dt = " + format_number(scene.system.dt) + " is below the clock's resolution at t = " +
                     format_number(end) + " (the time would stop advancing)");
  const Diagnostics d = sys.diagnostics();
  const std::string column = nonfinite_column(d);
  if (!column.empty())
    throw SceneError("the initial state's " + column + " is not finite (" +
                     format_number(column == "kinetic" ? d.kinetic : d.potential) +
                     "): velocities, masses or positions too large for double precision");
}

}  // namespace partix::cli
