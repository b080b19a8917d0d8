#pragma once
// The shipped scenes, shrunk for tests: large generated systems keep their
// code paths (tree, groups, parallel splits) at a size that stays short.
#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "partix/partix_scene.hpp"

namespace partix {

inline std::vector<std::string> scene_files() {
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator(PARTIX_SCENES))
    if (e.path().extension() == ".toml") out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

// Large generated systems are shrunk so that the test stays short; the
// code paths (tree, groups, parallel splits) are the same. Sanitizers (TSan
// runs this 50x slower) shrink them further: still several tasks a loop.
#ifdef PARTIX_SANITIZED
constexpr std::int64_t kScale = 4, kGeneratedSteps = 4, kFixedSteps = 100;
#else
constexpr std::int64_t kScale = 1, kGeneratedSteps = 20, kFixedSteps = 400;
#endif

inline void shrink(SceneDesc& s) {
  auto cap = [](std::int64_t& n, std::int64_t most) { n = std::min(n, most / kScale); };
  for (GeneratorDesc& g : s.generators) {
    if (auto* p = g.get_if<PlummerDesc>()) cap(p->count, 6000);
    if (auto* u = g.get_if<UniformBoxDesc>()) cap(u->count, 6000);
    if (auto* d = g.get_if<DiskGalaxyDesc>())
      cap(d->disk_count, 3000), cap(d->bulge.count, 500), cap(d->halo.count, 1500);
    if (auto* l = g.get_if<GrainLatticeDesc>())
      l->counts[2] = std::max<std::int64_t>(1, std::min(l->counts[2], 3000 / kScale / (l->counts[0] * l->counts[1])));
    if (auto* f = g.get_if<FluidBlockDesc>()) {
      // Fewer layers at the same spacing (the smoothing length is checked
      // against it).
      const auto c = f->counts();
      const std::int64_t layers = std::max<std::int64_t>(1, std::min(c[2], 3000 / kScale / (c[0] * c[1])));
      f->max.z = f->min.z + f->spacing * static_cast<double>(layers);
    }
    if (auto* c = g.get_if<CrowdDesc>()) {
      if (c->count > 0) cap(c->count, 3000);
      if (c->count == 0)
        c->density =
            std::min(c->density, 3000.0 / kScale / ((c->region[2] - c->region[0]) * (c->region[3] - c->region[1])));
    }
    if (auto* pr = g.get_if<GalaxyPairDesc>())
      cap(pr->galaxy.disk_count, 2000), cap(pr->galaxy.bulge.count, 300), cap(pr->galaxy.halo.count, 700);
  }
}

}  // namespace partix
