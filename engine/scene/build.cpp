#include <algorithm>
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
      springs.push_back(
          {static_cast<std::uint32_t>(prev), static_cast<std::uint32_t>(i), rest, d.stiffness, d.damping});
    prev = i;
  }
}

void place_cloth(const ClothDesc& d, Placer& p, std::vector<Spring>& springs) {
  const int n = d.count;
  const double h = d.size / (n - 1);
  std::vector<std::uint32_t> id(static_cast<std::size_t>(n) * n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const bool pinned = d.pin_corners && j == n - 1 && (i == 0 || i == n - 1);
      id[j * n + i] =
          static_cast<std::uint32_t>(p.place(d.origin + Vec3{i * h, j * h, 0.0}, {}, d.mass, std::nullopt, pinned));
    }
  // (di, dj) offsets of each spring family from particle (i, j).
  struct Family {
    int di, dj;
    double ks;
  };
  const Family families[] = {{1, 0, d.stiffness},        {0, 1, d.stiffness},      {1, 1, d.shear_stiffness},
                             {-1, 1, d.shear_stiffness}, {2, 0, d.bend_stiffness}, {0, 2, d.bend_stiffness}};
  for (const Family& f : families)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const int i2 = i + f.di, j2 = j + f.dj;
        if (i2 < 0 || i2 >= n || j2 >= n) continue;
        const double rest = h * std::sqrt(static_cast<double>(f.di * f.di + f.dj * f.dj));
        springs.push_back({id[j * n + i], id[j2 * n + i2], rest, f.ks, d.damping});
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

// Every per-particle mass value the scene will place (unset: the uniform
// mass). One value: no mass array, that value is the uniform mass.
std::vector<double> scene_masses(const SceneDesc& s) {
  const double um = s.system.uniform_mass;
  std::vector<double> m;
  for (const BodyDesc& b : s.bodies) m.push_back(b.mass.value_or(um));
  for (const GeneratorDesc& g : s.generators) {
    if (const auto* r = std::get_if<RopeDesc>(&g)) m.push_back(r->mass.value_or(um));
    if (const auto* o = std::get_if<OrbitDesc>(&g)) m.push_back(o->mass.value_or(um));
    if (const auto* c = std::get_if<ClothDesc>(&g)) m.push_back(c->mass.value_or(um));
    if (const auto* p = std::get_if<PlummerDesc>(&g)) m.push_back(p->mass / static_cast<double>(p->count));
    if (const auto* d = std::get_if<DiskGalaxyDesc>(&g))
      for (double v : distinct_masses(*d)) m.push_back(v);
    if (const auto* pr = std::get_if<GalaxyPairDesc>(&g))
      for (double v : distinct_masses(pr->galaxy)) m.push_back(v), m.push_back(v * pr->mass_ratio);
  }
  for (const EmitterDesc& e : s.emitters) m.push_back(e.mass > 0.0 ? e.mass : um);
  std::sort(m.begin(), m.end());
  m.erase(std::unique(m.begin(), m.end()), m.end());
  return m;
}

double gravity_constant(const SceneDesc& s) {
  for (const ForceDesc& f : s.forces)
    if (const auto* g = std::get_if<GravityDesc>(&f)) return g->G;
  return 1.0;
}

void place_set(const ParticleSet& set, Placer& p) {
  ParticleStore& st = p.store;
  const std::size_t first = st.add(set.size());
  const std::vector<double>* src[6] = {&set.x, &set.y, &set.z, &set.vx, &set.vy, &set.vz};
  for (int c = 0; c < 3; ++c) {
    std::copy(src[c]->begin(), src[c]->end(), st.component(Attr::Position, c) + first);
    std::copy(src[3 + c]->begin(), src[3 + c]->end(), st.component(Attr::Velocity, c) + first);
  }
  if (st.has(Attr::Mass)) std::copy(set.m.begin(), set.m.end(), st.scalar(Attr::Mass) + first);
  if (st.has(Attr::Radius)) std::fill_n(st.scalar(Attr::Radius) + first, set.size(), p.uniform_radius);
}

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
  if (scene_masses(s).size() > 1) a.insert(Attr::Mass);
  for (const BodyDesc& b : s.bodies) {
    if (b.radius) a.insert(Attr::Radius);
    if (b.pinned) a.insert(Attr::Pinned);
  }
  for (const GeneratorDesc& g : s.generators) {
    if (const auto* r = std::get_if<RopeDesc>(&g); r && (r->pin_start || r->pin_end)) a.insert(Attr::Pinned);
    if (const auto* c = std::get_if<ClothDesc>(&g); c && c->pin_corners) a.insert(Attr::Pinned);
  }
  for (const EmitterDesc& e : s.emitters) {
    a.insert(Attr::Age);
    a.insert(Attr::Lifetime);
    if (e.radius_particle > 0.0) a.insert(Attr::Radius);
  }
  if (s.radius) a.insert(Attr::Radius);
  return a;
}

std::unique_ptr<System> build_system(const SceneDesc& s) {
  SystemDesc desc = s.system;
  desc.attributes = scene_attributes(s);
  if (const auto masses = scene_masses(s); masses.size() == 1) desc.uniform_mass = masses[0];
  auto sys = std::make_unique<System>(desc);
  Placer placer{sys->store(), s.radius.value_or(0.0)};
  std::vector<Spring> generated;
  for (const BodyDesc& b : s.bodies) placer.place(b.position, b.velocity, b.mass, b.radius, b.pinned);
  const double G = gravity_constant(s);
  for (std::size_t k = 0; k < s.generators.size(); ++k) {
    const GeneratorDesc& g = s.generators[k];
    // Each generator draws from its own streams of the scene seed.
    const std::uint64_t stream = 1000 + 64 * k;
    if (const auto* r = std::get_if<RopeDesc>(&g)) place_rope(*r, placer, generated);
    if (const auto* c = std::get_if<ClothDesc>(&g)) place_cloth(*c, placer, generated);
    if (const auto* o = std::get_if<OrbitDesc>(&g)) place_orbit(*o, placer);
    if (const auto* p = std::get_if<PlummerDesc>(&g)) place_set(sample_plummer(*p, G, s.system.seed, stream), placer);
    if (const auto* d = std::get_if<DiskGalaxyDesc>(&g))
      place_set(sample_disk_galaxy(*d, G, s.system.seed, stream), placer);
    if (const auto* pr = std::get_if<GalaxyPairDesc>(&g))
      place_set(sample_galaxy_pair(*pr, G, s.system.seed, stream), placer);
    if (const auto* u = std::get_if<UniformBoxDesc>(&g)) place_uniform_box(*u, sys->store(), s.system.seed, stream);
  }
  if (!generated.empty()) sys->add_kernel(std::make_unique<Springs>(std::move(generated)));
  const ParticleStore& st = sys->store();
  for (const ForceDesc& f : s.forces) {
    if (const auto* u = std::get_if<UniformFieldDesc>(&f)) sys->add_kernel(std::make_unique<UniformField>(*u));
    if (const auto* d = std::get_if<DragDesc>(&f)) sys->add_kernel(std::make_unique<Drag>(*d));
    if (const auto* c = std::get_if<CentralAttractorDesc>(&f)) sys->add_kernel(std::make_unique<CentralAttractor>(*c));
    if (const auto* gr = std::get_if<GravityDesc>(&f)) sys->add_kernel(make_gravity(*gr));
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
