// `partix plugins`: every registered plug-in with its keys, as text or as
// the Markdown tables of the README's scene reference.
#include <cstdio>
#include <string>

#include "commands.hpp"
#include "partix/partix_scene.hpp"

namespace partix::cli {
namespace {

void print_table(const char* title, const std::vector<const PluginDoc*>& docs, bool markdown) {
  if (markdown)
    std::printf("\n### %s\n\n", title);
  else
    std::printf("%s\n", title);
  for (const PluginDoc* d : docs) {
    if (markdown) {
      std::printf("**`%s`**: %s\n\n", d->name.c_str(), d->summary.c_str());
      if (d->keys.empty()) continue;
      std::printf("| key | default | unit | meaning |\n|---|---|---|---|\n");
      for (const KeyDoc& k : d->keys)
        std::printf("| `%s` | %s | %s | %s |\n", k.key.c_str(), k.default_value.c_str(), k.unit.c_str(),
                    k.meaning.c_str());
      std::printf("\n");
    } else {
      std::printf("  %-22s %s\n", d->name.c_str(), d->summary.c_str());
      for (const KeyDoc& k : d->keys)
        std::printf("      %-20s %-14s %-18s %s\n", k.key.c_str(), k.default_value.c_str(), k.unit.c_str(),
                    k.meaning.c_str());
    }
  }
}

template <class P>
std::vector<const PluginDoc*> docs_of(const PluginTable<P>& t) {
  std::vector<const PluginDoc*> out;
  for (const P& p : t.all()) out.push_back(&p.doc);
  return out;
}

}  // namespace

int plugins(bool markdown) {
  register_scene_plugins();
  const Registry& r = registry();
  print_table("force kernels ([[forces]] type)", docs_of(r.kernels), markdown);
  print_table("generators ([[generators]] type)", docs_of(r.generators), markdown);
  print_table("colliders ([[colliders]] type)", docs_of(r.colliders), markdown);
  print_table("emitter shapes ([[emitters]] shape)", docs_of(r.emit_shapes), markdown);
  print_table("integrators (simulation.integrator)", docs_of(r.integrators), markdown);
  return 0;
}

}  // namespace partix::cli
