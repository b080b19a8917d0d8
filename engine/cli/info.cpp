#include <cstdio>

#include "commands.hpp"
#include "partix/partix.hpp"
#include "partix/spatial/neighbors.hpp"

namespace partix::cli {
namespace {

void print_spatial(const System& sys) {
  if (const Neighbors* nb = sys.neighbors())
    std::printf("spatial     %s\n", nb->describe().c_str());
  else
    std::printf("spatial     none (no kernel of this scene needs neighbour search or an octree)\n");
}

}  // namespace

int info(const std::string& path, const std::vector<std::string>& sets) {
  try {
    const SceneDesc scene = load_scene(path, sets);
    const auto sys = build_system(scene);
    const ParticleStore& st = sys->store();
    std::printf("scene       %s (%s)\n", scene.name.c_str(), path.c_str());
    std::printf("particles   %zu at start, %zu emitter(s)\n", st.size(), sys->emitter_count());
    std::printf("integrator  %s: %s\n", std::string(sys->integrator().name()).c_str(),
                std::string(sys->integrator().doc()).c_str());
    std::printf("step        dt = %g, %lld steps\n", scene.system.dt, static_cast<long long>(scene.steps));
    std::printf("kernels     %s\n", sys->kernels().empty() ? "none" : "");
    for (const auto& k : sys->kernels()) std::printf("  %s\n", k->describe().c_str());
    std::printf("colliders   %zu\n", sys->colliders().size());
    bool octree = false;
    for (const auto& k : sys->kernels()) octree |= k->needs().spatial == Spatial::Octree;
    if (octree)
      std::printf("spatial     octree, owned by the gravity kernel and built at every force evaluation\n");
    else
      print_spatial(*sys);
    std::printf("attributes\n");
    for (int k = 0; k < kAttrCount; ++k) {
      const Attr a = static_cast<Attr>(k);
      if (!st.has(a)) continue;
      const AttrInfo i = attr_info(a);
      std::printf("  %-13s %d x %-6s %3d B/particle\n", std::string(i.name).c_str(), i.components,
                  i.bytes_per_component == 8 ? (a == Attr::Id ? "u64" : "f64") : "u8",
                  i.components * i.bytes_per_component);
    }
    if (!st.has(Attr::Mass)) std::printf("  mass          uniform, one scalar (%g), no array\n", st.uniform_mass());
    std::printf("bytes       %zu per particle in the store\n", st.bytes_per_particle());
    if (const Neighbors* nb = sys->neighbors())
      std::printf("            %.1f per particle in neighbour search\n", nb->bytes_per_particle());
    return 0;
  } catch (const SceneError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return kExitScene;
  }
}

}  // namespace partix::cli
