#include <cmath>
#include <stdexcept>

#include "partix/core/error.hpp"
#include "partix/core/parallel.hpp"
#include "partix/core/rng.hpp"
#include "partix/forces/springs.hpp"
#include "partix/scene/scene_desc.hpp"

namespace partix {
namespace {

struct Placer {
  ParticleStore& store;
  double uniform_radius;

  std::size_t place(const Vec3& x, const Vec3& v, std::optional<double> mass, std::optional<double> radius,
                    bool pinned) {
    const std::size_t i = store.add(1);
    for (int c = 0; c < 3; ++c) {
      store.component(Attr::Position, c)[i] = x[c];
      store.component(Attr::Velocity, c)[i] = v[c];
    }
    if (store.has(Attr::Mass)) store.scalar(Attr::Mass)[i] = mass.value_or(store.uniform_mass());
    if (store.has(Attr::Radius)) store.scalar(Attr::Radius)[i] = radius.value_or(uniform_radius);
    if (store.has(Attr::Pinned)) store.flags(Attr::Pinned)[i] = pinned ? 1 : 0;
    return i;
  }
};

void place_rope(const RopeDesc& d, Placer& p, std::vector<Spring>& springs) {
  const Vec3 step = (d.end - d.start) * (1.0 / (d.count - 1));
  const double rest = norm(step);
  std::size_t prev = 0;
  for (int k = 0; k < d.count; ++k) {
    const bool pinned = (k == 0 && d.pin_start) || (k == d.count - 1 && d.pin_end);
    const std::size_t i = p.place(d.start + step * k, {}, d.mass, std::nullopt, pinned);
    if (k > 0)
      springs.push_back({static_cast<std::uint32_t>(prev), static_cast<std::uint32_t>(i), rest, d.stiffness, d.damping});
    prev = i;
  }
}

void place_uniform_box(const UniformBoxDesc& d, ParticleStore& st, std::uint64_t seed, std::uint64_t stream) {
  const auto n = static_cast<std::size_t>(d.count);
  const std::size_t first = st.add(n);
  double* x = st.vec(Attr::Position);
  double* v = st.vec(Attr::Velocity);
  const std::size_t sd = st.stride();
  parallel_for(n, kElementGrain, [&](std::size_t b, std::size_t e) {
    for (std::size_t k = b; k < e; ++k) {
      CounterRng rng(seed, stream, k);
      const std::size_t i = first + k;
      for (int c = 0; c < 3; ++c)
        x[c * sd + i] = (c == 2 && d.dimensions == 2) ? 0.5 * (d.min.z + d.max.z) : rng.uniform(d.min[c], d.max[c]);
      const double phi = 2.0 * 3.141592653589793 * rng.uniform();
      const double cz = d.dimensions == 2 ? 0.0 : rng.uniform(-1.0, 1.0), sz = std::sqrt(1.0 - cz * cz);
      const double u[3] = {sz * std::cos(phi), sz * std::sin(phi), cz};
      for (int c = 0; c < 3; ++c) v[c * sd + i] = d.speed * u[c] + d.velocity[c];
    }
  });
}

void place_orbit(const OrbitDesc& d, Placer& p) {
  // Pericentre distance a(1-e), speed from the vis-viva equation.
  const double rp = d.semi_major_axis * (1.0 - d.eccentricity);
  const double vp = std::sqrt(d.gm * (1.0 + d.eccentricity) / rp);
  p.place(d.center + Vec3{rp, 0.0, 0.0}, {0.0, vp, 0.0}, d.mass, std::nullopt, false);
}

bool differs(std::optional<double> m, double uniform) { return m && *m != uniform; }

// Plans (and builds once) neighbour search now, so a choice that cannot
// serve the scene's kernels is a scene error before any step runs.
void prepare_neighbors(System& sys) {
  try {
    sys.prepare_neighbors();
  } catch (const std::invalid_argument& e) {
    throw SceneError(std::string("simulation.neighbors: ") + e.what());
  }
}

}  // namespace

AttrSet scene_attributes(const SceneDesc& s) {
  AttrSet a = kCoreAttrs;
  a.insert(s.system.attributes);
  const double um = s.system.uniform_mass;
  for (const BodyDesc& b : s.bodies) {
    if (differs(b.mass, um)) a.insert(Attr::Mass);
    if (b.radius) a.insert(Attr::Radius);
    if (b.pinned) a.insert(Attr::Pinned);
  }
  for (const GeneratorDesc& g : s.generators) {
    if (const auto* r = std::get_if<RopeDesc>(&g)) {
      if (differs(r->mass, um)) a.insert(Attr::Mass);
      if (r->pin_start || r->pin_end) a.insert(Attr::Pinned);
    } else if (const auto* o = std::get_if<OrbitDesc>(&g); o && differs(o->mass, um)) {
      a.insert(Attr::Mass);
    }
  }
  for (const EmitterDesc& e : s.emitters) {
    a.insert(Attr::Age);
    a.insert(Attr::Lifetime);
    if (e.mass > 0.0 && e.mass != um) a.insert(Attr::Mass);
    if (e.radius_particle > 0.0) a.insert(Attr::Radius);
  }
  if (s.radius) a.insert(Attr::Radius);
  return a;
}

std::unique_ptr<System> build_system(const SceneDesc& s) {
  SystemDesc desc = s.system;
  desc.attributes = scene_attributes(s);
  auto sys = std::make_unique<System>(desc);
  Placer placer{sys->store(), s.radius.value_or(0.0)};
  std::vector<Spring> generated;
  for (const BodyDesc& b : s.bodies) placer.place(b.position, b.velocity, b.mass, b.radius, b.pinned);
  for (std::size_t k = 0; k < s.generators.size(); ++k) {
    const GeneratorDesc& g = s.generators[k];
    // Each generator draws from its own streams of the scene seed.
    const std::uint64_t stream = 1000 + 64 * k;
    if (const auto* r = std::get_if<RopeDesc>(&g)) place_rope(*r, placer, generated);
    if (const auto* o = std::get_if<OrbitDesc>(&g)) place_orbit(*o, placer);
    if (const auto* u = std::get_if<UniformBoxDesc>(&g)) place_uniform_box(*u, sys->store(), s.system.seed, stream);
  }
  if (!generated.empty()) sys->add_kernel(std::make_unique<Springs>(std::move(generated)));
  const ParticleStore& st = sys->store();
  for (const ForceDesc& f : s.forces) {
    if (const auto* u = std::get_if<UniformFieldDesc>(&f)) sys->add_kernel(std::make_unique<UniformField>(*u));
    if (const auto* d = std::get_if<DragDesc>(&f)) sys->add_kernel(std::make_unique<Drag>(*d));
    if (const auto* c = std::get_if<CentralAttractorDesc>(&f)) sys->add_kernel(std::make_unique<CentralAttractor>(*c));
    if (const auto* bd = std::get_if<BoidsDesc>(&f)) {
      BoidsDesc d = *bd;
      d.seed = s.system.seed;
      sys->add_kernel(std::make_unique<Boids>(d));
    }
    if (const auto* sp = std::get_if<SpringsDesc>(&f)) {
      std::vector<Spring> springs;
      for (const auto& p : sp->pairs) {
        if (p[0] >= st.size() || p[1] >= st.size() || p[0] == p[1])
          throw SceneError("springs: pair [" + std::to_string(p[0]) + ", " + std::to_string(p[1]) +
                           "] does not name two particles of the scene");
        double len = 0.0;
        for (int c = 0; c < 3; ++c) {
          const double dx = st.component(Attr::Position, c)[p[0]] - st.component(Attr::Position, c)[p[1]];
          len += dx * dx;
        }
        springs.push_back({p[0], p[1], sp->rest_length.value_or(std::sqrt(len)), sp->stiffness, sp->damping});
      }
      sys->add_kernel(std::make_unique<Springs>(std::move(springs)));
    }
  }
  for (const ColliderDesc& c : s.colliders) sys->add_collider(c);
  for (const EmitterDesc& e : s.emitters) sys->add_emitter(e);
  prepare_neighbors(*sys);
  return sys;
}

}  // namespace partix
