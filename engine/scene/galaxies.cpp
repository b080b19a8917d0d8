// The self-gravitating generators as plug-ins: Plummer sphere, disk galaxy,
// galaxy pair (samplers in initial_conditions.cpp).
#include <algorithm>

#include "partix/core/particle_store.hpp"
#include "partix/forces/gravity.hpp"
#include "partix/plugin/registry.hpp"
#include "partix/scene/initial_conditions.hpp"
#include "partix/scene/scene_desc.hpp"

namespace partix {

void PlummerDesc::masses(const SceneDesc&, std::vector<double>& out) const {
  out.push_back(mass / static_cast<double>(count));
}
void PlummerDesc::place(PlaceContext& c) const {
  place_set(sample_plummer(*this, gravity_constant(c.scene), c.seed, c.stream), c);
}

void DiskGalaxyDesc::masses(const SceneDesc&, std::vector<double>& out) const {
  for (double v : distinct_masses(*this)) out.push_back(v);
}
namespace {

// Disk, bulge, halo as GADGET's PartType2, 3, 1 (the sampler's order).
void set_components(ParticleStore& st, std::size_t first, const DiskGalaxyDesc& d) {
  if (!st.has(Attr::Type)) return;
  std::uint8_t* t = st.flags(Attr::Type);
  const std::size_t nd = static_cast<std::size_t>(d.disk_count), nb = static_cast<std::size_t>(d.bulge.count),
                    nh = static_cast<std::size_t>(d.halo.count);
  std::fill_n(t + first, nd, static_cast<std::uint8_t>(ParticleType::Disk));
  std::fill_n(t + first + nd, nb, static_cast<std::uint8_t>(ParticleType::Bulge));
  std::fill_n(t + first + nd + nb, nh, static_cast<std::uint8_t>(ParticleType::Halo));
}

}  // namespace

// A disk or a bulge is not GADGET's default PartType1: their particles
// carry their type (a halo alone needs none).
AttrSet DiskGalaxyDesc::attributes() const {
  return disk_count > 0 || bulge.count > 0 ? AttrSet{Attr::Type} : AttrSet{};
}

void DiskGalaxyDesc::place(PlaceContext& c) const {
  const std::size_t first = c.store.size();
  place_set(sample_disk_galaxy(*this, gravity_constant(c.scene), c.seed, c.stream), c);
  set_components(c.store, first, *this);
}

void GalaxyPairDesc::masses(const SceneDesc&, std::vector<double>& out) const {
  for (double v : distinct_masses(galaxy)) out.push_back(v), out.push_back(v * mass_ratio);
}
void GalaxyPairDesc::place(PlaceContext& c) const {
  const std::size_t first = c.store.size();
  place_set(sample_galaxy_pair(*this, gravity_constant(c.scene), c.seed, c.stream), c);
  set_components(c.store, first, galaxy);
  set_components(c.store, first + galaxy.particles(), galaxy);
}

double gravity_constant(const SceneDesc& s) {
  for (const ForceDesc& f : s.forces)
    if (const auto* g = f.get_if<GravityDesc>()) return g->G;
  return 1.0;
}

namespace {

constexpr std::int64_t kMaxCount = 2'000'000'000;
constexpr Range kUnitOpen{0.0, 1.0, false, true};

SpheroidDesc read_spheroid(Keys& r, const std::string& prefix, SpheroidDesc d) {
  d.count = r.integer(prefix + "_count", d.count, 0, kMaxCount);
  d.mass = r.number(prefix + "_mass", d.mass, kNonNegative);
  d.scale_radius = r.number(prefix + "_scale", d.scale_radius, kPositive);
  d.truncation = r.number(prefix + "_truncation", d.truncation, kNonNegative);
  d.profile = r.choice(prefix + "_profile", "hernquist", {"hernquist", "plummer"}) == "plummer"
                  ? SpheroidProfile::Plummer
                  : SpheroidProfile::Hernquist;
  if ((d.count > 0) != (d.mass > 0))
    r.fail(prefix + "_mass", "a component needs both a count > 0 and a mass > 0 (or neither)");
  if (d.truncation > 0 && d.truncation <= d.scale_radius)
    r.fail(prefix + "_truncation", "expected 0 (none) or a radius beyond the scale radius");
  return d;
}

DiskGalaxyDesc read_disk_galaxy(Keys& r) {
  DiskGalaxyDesc d;
  d.disk_count = r.integer("disk_count", d.disk_count, 0, kMaxCount);
  d.disk_mass = r.number("disk_mass", d.disk_mass, kPositive);
  d.scale_length = r.number("scale_length", d.scale_length, kPositive);
  d.scale_height = r.number("scale_height", d.scale_height, kPositive);
  d.dispersion = r.number("dispersion", d.dispersion, kUnitOpen);
  d.disk_truncation = r.number("disk_truncation", d.disk_truncation, Range{1.0, 1e308, false, false});
  d.bulge = read_spheroid(r, "bulge", d.bulge);
  d.halo = read_spheroid(r, "halo", d.halo);
  d.center = r.vec3("center", d.center);
  d.velocity = r.vec3("velocity", d.velocity);
  d.spin = r.vec3("spin", d.spin);
  if (norm(d.spin) == 0.0) r.fail("spin", "expected a non-zero axis");
  if (d.disk_count == 0) r.fail("disk_count", "expected a disk of at least one particle");
  return d;
}

std::vector<KeyDoc> disk_keys() {
  std::vector<KeyDoc> k = {{"disk_count", "100000", "", "disk particles, >= 1"},
                           {"disk_mass", "1", "mass", "> 0"},
                           {"scale_length", "1", "length", "R_d of the exponential disk, > 0"},
                           {"scale_height", "0.1", "length", "z_0 of the sech^2 vertical profile, > 0"},
                           {"dispersion", "0.1", "", "radial velocity dispersion / circular speed, in [0, 1)"},
                           {"disk_truncation", "10", "scale lengths", "outer radius, >= 1"},
                           {"center", "[0, 0, 0]", "length", ""},
                           {"velocity", "[0, 0, 0]", "length/time", ""},
                           {"spin", "[0, 0, 1]", "", "disk angular momentum direction, non-zero"}};
  for (const char* c : {"bulge", "halo"}) {
    const std::string p = c;
    k.push_back({p + "_count", "0", "", "particles of the " + p + " (0: none)"});
    k.push_back({p + "_mass", "0", "mass", "> 0 with a count > 0"});
    k.push_back({p + "_scale", p == "bulge" ? "0.2" : "3", "length", "scale radius, > 0"});
    k.push_back({p + "_truncation", "0", "length", "outer radius (0: 30 scale radii), beyond the scale radius"});
    k.push_back({p + "_profile", "\"hernquist\"", "", "\"hernquist\" or \"plummer\""});
  }
  return k;
}

}  // namespace
}  // namespace partix

PARTIX_PLUGIN(generator_galaxies) {
  using namespace partix;
  registry.generators.add(
      {.doc = {.name = "plummer",
               .summary = "a Plummer sphere in virial equilibrium (Aarseth, Henon & Wielen 1974), N-body units",
               .keys = {{"count", "100000", "", "particles, >= 1"},
                        {"mass", "1", "mass", "total mass, > 0"},
                        {"scale_radius", "0.589 (3 pi / 16)", "length", "a, > 0"},
                        {"truncation", "0", "length", "outer radius (0: none), beyond 0.1 a"},
                        {"center", "[0, 0, 0]", "length", ""},
                        {"velocity", "[0, 0, 0]", "length/time", ""}}},
       .read = [](Keys& r, const SceneDesc&) -> GeneratorDesc {
         PlummerDesc d;
         d.count = r.integer("count", d.count, 1, kMaxCount);
         d.mass = r.number("mass", d.mass, kPositive);
         d.scale_radius = r.number("scale_radius", d.scale_radius, kPositive);
         d.truncation = r.number("truncation", d.truncation, kNonNegative);
         if (d.truncation > 0 && d.truncation <= 0.1 * d.scale_radius)
           r.fail("truncation", "expected 0 (none) or a radius beyond 0.1 scale radii");
         d.center = r.vec3("center", d.center);
         d.velocity = r.vec3("velocity", d.velocity);
         return d;
       }});
  registry.generators.add({.doc = {.name = "disk_galaxy",
                                   .summary = "an exponential disk with an optional bulge and halo as particles",
                                   .keys = disk_keys()},
                           .read = [](Keys& r, const SceneDesc&) -> GeneratorDesc { return read_disk_galaxy(r); }});
  std::vector<KeyDoc> pair = disk_keys();
  pair.push_back({"mass_ratio", "1", "", "second galaxy's masses / first's, > 0"});
  pair.push_back({"pericenter", "1", "length", "closest approach of the centres, > 0"});
  pair.push_back({"separation", "8", "length", "initial distance of the centres, >= pericenter"});
  pair.push_back({"spin2", "[0, 0, 1]", "", "disk axis of the second galaxy, non-zero"});
  registry.generators.add(
      {.doc = {.name = "galaxy_pair",
               .summary = "two disk galaxies on a parabolic orbit (Toomre & Toomre 1972)",
               .keys = pair},
       .read = [](Keys& r, const SceneDesc&) -> GeneratorDesc {
         GalaxyPairDesc d;
         d.galaxy = read_disk_galaxy(r);
         d.mass_ratio = r.number("mass_ratio", d.mass_ratio, kPositive);
         d.pericenter = r.number("pericenter", d.pericenter, kPositive);
         d.separation = r.number("separation", d.separation, Range{d.pericenter, 1e308, false, false});
         d.spin2 = r.vec3("spin2", d.spin2);
         if (norm(d.spin2) == 0.0) r.fail("spin2", "expected a non-zero axis");
         return d;
       }});
}
