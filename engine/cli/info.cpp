#include <cstdio>

#include "commands.hpp"
#include "partix/partix_scene.hpp"
#include "partix/system/stability.hpp"

namespace partix::cli {
namespace {

const char* type_name(AttrType t) {
  switch (t) {
    case AttrType::F64:
      return "f64";
    case AttrType::U64:
      return "u64";
    case AttrType::U8:
      return "u8";
  }
  return "?";
}

}  // namespace

int info(const std::string& path, const std::vector<std::string>& sets) {
  try {
    const SceneDesc scene = load_scene(path, sets);
    const auto sys = build_system(scene);
    check_start(path, scene, *sys);
    const ParticleStore& st = sys->store();
    std::printf("scene       %s (%s)\n", scene.name.c_str(), path.c_str());
    std::printf("particles   %zu at start, %zu emitter(s)\n", st.size(), sys->emitter_count());
    std::printf("integrator  %s: %s\n", std::string(sys->integrator().name()).c_str(),
                std::string(sys->integrator().doc()).c_str());
    if (scene.t_end)
      std::printf("step        dt = %g, to t_end = %g\n", scene.system.dt, *scene.t_end);
    else
      std::printf("step        dt = %g, %lld steps\n", scene.system.dt, static_cast<long long>(scene.steps));
    const StabilityAdvice advice = advise_stability(*sys);
    for (const std::string& line : advice.describe(scene.system.dt)) std::printf("stability   %s\n", line.c_str());
    if (const double bound = energy_bound(scene, *sys); bound > 0.0)
      std::printf("accuracy    the run stops%s when |E - E0| / |E0| > %g (checked at each diagnostics row%s)\n",
                  scene.accuracy.stop_on_energy_error ? "" : " with a warning", bound,
                  scene.accuracy.max_energy_error ? "" : "; the default, as the scene conserves energy");
    else
      std::printf("accuracy    no energy check (%s)\n",
                  scene.output.diagnostics_every == 0 ? "no diagnostics rows"
                  : scene.accuracy.max_energy_error   ? "simulation.max_energy_error = 0"
                  : sys->conserves_energy()
                      ? "the implicit method damps by design"
                      : "the scene does not conserve energy; simulation.max_energy_error switches it on");
    if (scene.accuracy.close_encounter > 0.0)
      std::printf("encounters  pairs closer than %g go to encounters.csv\n", scene.accuracy.close_encounter);
    std::printf("kernels     %s\n", sys->kernels().empty() ? "none" : "");
    for (const auto& k : sys->kernels()) std::printf("  %s\n", k->describe().c_str());
    std::printf("colliders   %zu\n", sys->colliders().size());
    for (const auto& c : sys->colliders()) std::printf("  %s\n", c->describe().c_str());
    const std::vector<std::string> spatial = sys->describe_spatial();
    if (spatial.empty())
      std::printf("spatial     none (no kernel of this scene needs neighbour search or an octree)\n");
    for (const std::string& line : spatial) std::printf("spatial     %s\n", line.c_str());
    std::printf("attributes\n");
    for (Attr a : st.attributes()) {
      const AttrInfo& i = attr_info(a);
      const int rows = st.rows(a);
      std::printf("  %-13s %d x %-6s %3d B/particle%s\n", std::string(i.name).c_str(), rows, type_name(i.type),
                  rows * i.bytes_per_component(),
                  rows != i.components ? (a == Attr::Position   ? " (with the integrated rotation vector)"
                                          : a == Attr::Velocity ? " (with the angular velocity)"
                                                                : " (with the angular acceleration)")
                                       : "");
    }
    if (!st.has(Attr::Mass)) std::printf("  mass          uniform, one scalar (%g), no array\n", st.uniform_mass());
    const int last_good = 16 * st.rows(Attr::Position);
    if (scene.system.rollback)
      std::printf(
          "  last good     2 x %d x f64    %3d B/particle (position and velocity of the step's start; "
          "simulation.rollback = false drops them)\n",
          st.rows(Attr::Position), last_good);
    std::printf("bytes       %zu per particle in the store%s\n",
                st.bytes_per_particle() + (scene.system.rollback ? static_cast<std::size_t>(last_good) : 0),
                scene.system.rollback ? " (with the last good state)" : "");
    if (const double b = sys->spatial_bytes_per_particle(); b > 0)
      std::printf("            %.1f per particle in spatial structures\n", b);
    return 0;
  } catch (const SceneError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return kExitScene;
  }
}

}  // namespace partix::cli
