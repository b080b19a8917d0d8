#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "partix/core/error.hpp"
#include "partix/forces/gravity.hpp"
#include "partix/forces/springs.hpp"
#include "partix/plugin/keys.hpp"
#include "partix/scene/scene_desc.hpp"
#include "partix/system/collider.hpp"

namespace partix {

std::vector<double> scene_masses(const SceneDesc& s) {
  const double um = s.system.uniform_mass;
  std::vector<double> m;
  for (const BodyDesc& b : s.bodies) m.push_back(b.mass.value_or(um));
  for (const GeneratorDesc& g : s.generators) g.masses(s, m);
  for (const EmitterDesc& e : s.emitters) m.push_back(e.mass > 0.0 ? e.mass : um);
  // Masses drawn per particle cannot share one scalar.
  auto fills_mass = [](const std::vector<AttributeFill>& set) {
    return std::any_of(set.begin(), set.end(), [](const AttributeFill& f) { return f.attr == Attr::Mass; });
  };
  bool per_particle = false;
  for (const BodyDesc& b : s.bodies) per_particle |= fills_mass(b.set);
  for (const GeneratorDesc& g : s.generators) per_particle |= fills_mass(g.set);
  for (const EmitterDesc& e : s.emitters) per_particle |= fills_mass(e.set);
  if (per_particle) m.push_back(-1.0);  // a second value: the plan keeps a mass array
  std::sort(m.begin(), m.end());
  m.erase(std::unique(m.begin(), m.end()), m.end());
  return m;
}

namespace {

// Plans (and builds once) the spatial structures now, so a choice that
// cannot serve the scene's kernels is a scene error before any step runs.
void prepare_spatial(System& sys) {
  try {
    sys.prepare_neighbors();
  } catch (const std::invalid_argument& e) {
    throw SceneError(std::string("simulation.neighbors: ") + e.what());
  }
}

// A kernel whose attributes were not declared by its description would
// find them zero-filled after placement (a per-particle value silently
// lost): a plug-in bug, reported by name.
void check_declared(const ForceKernel& k, AttrSet placed) {
  const AttrSet missing = k.needs().attributes.minus(placed);
  if (missing.empty()) return;
  std::string names;
  for (Attr a : missing) names += (names.empty() ? "" : ", ") + std::string(attr_info(a).name);
  throw std::logic_error("force kernel '" + std::string(k.name()) + "' needs attribute(s) " + names +
                         " that its description's attributes() did not declare before particles were placed");
}

}  // namespace

std::size_t placed_particles(const SceneDesc& s) {
  std::size_t n = s.bodies.size();
  for (const GeneratorDesc& g : s.generators) n += g.particles();
  return n;
}

AttrSet scene_attributes(const SceneDesc& s) {
  AttrSet a = kCoreAttrs;
  a.insert(s.system.attributes);
  if (scene_masses(s).size() > 1) a.insert(Attr::Mass);
  for (const BodyDesc& b : s.bodies) {
    if (b.radius) a.insert(Attr::Radius);
    if (b.pinned) a.insert(Attr::Pinned);
    for (const AttributeFill& f : b.set) a.insert(f.attr);
  }
  for (const GeneratorDesc& g : s.generators) {
    a.insert(g.attributes());
    for (const AttributeFill& f : g.set) a.insert(f.attr);
  }
  for (const ForceDesc& f : s.forces) a.insert(f.attributes());
  for (const EmitterDesc& e : s.emitters) {
    a.insert(Attr::Age);
    a.insert(Attr::Lifetime);
    if (e.radius_particle > 0.0) a.insert(Attr::Radius);
    for (const AttributeFill& f : e.set) a.insert(f.attr);
  }
  if (s.radius) a.insert(Attr::Radius);
  return a;
}

namespace {

std::string gigabytes(double bytes) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g GB", bytes / 1e9);
  return b;
}

// Physical memory, or the container's limit (cgroup v2) when lower; 0 when
// neither can be read.
double machine_memory() {
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
  double m = pages > 0 && page > 0 ? static_cast<double>(pages) * static_cast<double>(page) : 0.0;
  if (std::FILE* f = std::fopen("/sys/fs/cgroup/memory.max", "r")) {
    double limit = 0.0;
    if (std::fscanf(f, "%lf", &limit) == 1 && limit > 0.0 && (m == 0.0 || limit < m)) m = limit;
    std::fclose(f);
  }
  return m;
}

// What the scene will allocate, against the machine's memory, before any
// allocation: a count that cannot fit is refused with its numbers rather
// than ending in std::bad_alloc after filling memory (or overflowing a
// size). Per particle: the attributes, the last good state, and a margin for
// the spatial structures (the octree takes about 150 B).
void check_memory(const SceneDesc& s, AttrSet attrs) {
  double per = 0.0;
  for (Attr a : attrs) per += attr_info(a).bytes();
  if (s.system.rollback) per += 48.0;
  per += 160.0;
  const double memory = machine_memory();
  if (!(memory > 0.0)) return;  // unknown: nothing to check against
  // Particle indices are 32-bit in the spatial structures.
  const double most = std::min(memory / per, 4294967294.0);
  double placed = static_cast<double>(s.bodies.size());
  for (const GeneratorDesc& g : s.generators) placed += static_cast<double>(g.particles());
  if (placed > most)
    throw SceneError("the scene places " + std::to_string(static_cast<unsigned long long>(placed)) +
                     " particles, about " + gigabytes(placed * per) + " at " + format_number(per) +
                     " B a particle; this machine holds at most " + format_number(std::floor(most)) + " (" +
                     gigabytes(memory) + " of memory)");
  double emitted = 0.0;  // one step of every emitter together
  for (std::size_t k = 0; k < s.emitters.size(); ++k) {
    const double per_step = s.emitters[k].rate * s.system.dt;
    emitted += per_step;
    if (!(emitted + placed <= most))
      throw SceneError("emitters[" + std::to_string(k) + "].rate = " + format_number(s.emitters[k].rate) +
                       " with dt = " + format_number(s.system.dt) + " emits " + format_number(per_step) +
                       " particles a step; this machine holds at most " +
                       std::to_string(static_cast<unsigned long long>(most)));
  }
}

}  // namespace

namespace {

// Block time steps measure their criterion in the gravitational softening
// unless the scene gives a length (the loader refuses scene files that give
// neither; without one every particle takes dt).
void resolve_block_length(const SceneDesc& s, BlockDesc& b) {
  if (s.system.integrator != "block-leapfrog" || b.length > 0.0) return;
  for (const ForceDesc& f : s.forces)
    if (const GravityDesc* g = f.get_if<GravityDesc>(); g && g->softening > 0.0) {
      b.length = g->softening;
      return;
    }
}

}  // namespace

std::unique_ptr<System> build_system(const SceneDesc& s) {
  SystemDesc desc = s.system;
  resolve_block_length(s, desc.integrator_options.block);
  desc.attributes = scene_attributes(s);
  check_memory(s, desc.attributes);
  if (const auto masses = scene_masses(s); masses.size() == 1) desc.uniform_mass = masses[0];
  auto sys = std::make_unique<System>(desc);
  std::vector<Spring> generated;
  PlaceContext place{sys->store(), s, s.system.seed, 0, s.radius.value_or(0.0), generated};
  for (std::size_t k = 0; k < s.bodies.size(); ++k) {
    const BodyDesc& b = s.bodies[k];
    const std::size_t i = place.place(b.position, b.velocity, b.mass, b.radius, b.pinned);
    apply_fills(b.set, sys->store(), i, 1, s.system.seed,
                rng_stream(RngDomain::Fill, (std::uint64_t{2} << 40) + 64 * k));
  }
  for (std::size_t k = 0; k < s.generators.size(); ++k) {
    // Each generator draws from its own streams of the scene seed.
    place.stream = rng_stream(RngDomain::Generator, 64 * k);
    const std::size_t first = sys->store().size();
    s.generators[k].place(place);
    apply_fills(s.generators[k].set, sys->store(), first, sys->store().size() - first, s.system.seed,
                rng_stream(RngDomain::Fill, 64 * k));
  }
  const AttrSet placed = sys->store().attributes();
  if (!generated.empty()) sys->add_kernel(std::make_unique<Springs>(std::move(generated)));
  BuildContext ctx{*sys, s};
  for (const ForceDesc& f : s.forces) {
    std::unique_ptr<ForceKernel> k = f.build(ctx);
    check_declared(*k, placed);
    sys->add_kernel(std::move(k));
  }
  for (const ColliderDesc& c : s.colliders) sys->add_collider(c.build());
  for (const EmitterDesc& e : s.emitters) sys->add_emitter(e);
  if (s.system.integrator == "wh" && !sys->kepler_part().any())
    sys->add_warning(
        "integrator 'wh' finds no Kepler part to drift exactly (a [[forces]] of type \"gravity\" or an unsoftened "
        "\"central\" attractor): its drift is a straight line and the map is leapfrog");
  prepare_spatial(*sys);
  return sys;
}

}  // namespace partix
