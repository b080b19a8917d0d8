#include "partix/scene/grain_lattice.hpp"

#include <cmath>
#include <numbers>

#include "partix/core/error.hpp"
#include "partix/core/particle_store.hpp"
#include "partix/plugin/keys.hpp"
#include "partix/plugin/registry.hpp"
#include "partix/scene/scene_desc.hpp"

namespace partix {
namespace {
double mass_of(double density, double r) { return density * 4.0 / 3.0 * std::numbers::pi * r * r * r; }
}  // namespace

void GrainLatticeDesc::masses(const SceneDesc& s, std::vector<double>& out) const {
  if (density <= 0.0) {
    out.push_back(s.system.uniform_mass);
    return;
  }
  const double r0 = radius_max > 0.0 ? radius_min : s.radius.value_or(0.0);
  const double r1 = radius_max > 0.0 ? radius_max : r0;
  out.push_back(mass_of(density, r0));
  out.push_back(mass_of(density, r1));
}

void GrainLatticeDesc::place(PlaceContext& c) const {
  const double r0 = radius_max > 0.0 ? radius_min : c.uniform_radius;
  const double r1 = radius_max > 0.0 ? radius_max : r0;
  if (!(r0 > 0.0))
    throw SceneError("grain_lattice: grains need a radius (radius_min/radius_max or [particles] radius)");
  if (2.0 * r1 > spacing)
    throw SceneError("grain_lattice: spacing " + format_number(spacing) + " is below the largest diameter " +
                     format_number(2.0 * r1) + ": grains would overlap at the start");
  std::uint64_t k = 0;
  for (std::int64_t iz = 0; iz < counts[2]; ++iz)
    for (std::int64_t iy = 0; iy < counts[1]; ++iy)
      for (std::int64_t ix = 0; ix < counts[0]; ++ix, ++k) {
        CounterRng rng(c.seed, c.stream, k);
        const double r = r1 > r0 ? rng.uniform(r0, r1) : r0;
        // The centre may move by the free gap, so neighbours never overlap.
        const double slack = 0.5 * jitter * (spacing - 2.0 * r1);
        const Vec3 x{min.x + spacing * static_cast<double>(ix) + rng.uniform(-slack, slack),
                     min.y + spacing * static_cast<double>(iy) + rng.uniform(-slack, slack),
                     min.z + spacing * static_cast<double>(iz) + rng.uniform(-slack, slack)};
        c.place(x, velocity, density > 0.0 ? std::optional<double>(mass_of(density, r)) : std::nullopt, r);
      }
}

}  // namespace partix

PARTIX_PLUGIN(generator_grain_lattice) {
  using namespace partix;
  registry.generators.add(
      {.doc = {.name = "grain_lattice",
               .summary = "non-overlapping grains on a jittered cubic lattice, radii from a uniform distribution",
               .keys = {{"counts", "[10, 10, 10]", "", "sites along x, y, z, each >= 1"},
                        {"min", "[0, 0, 0]", "length", "centre of the first site"},
                        {"spacing", "1", "length", "distance between sites, >= the largest diameter"},
                        {"jitter", "0", "", "random offset as a fraction of the free gap, in [0, 1)"},
                        {"radius_min", "[particles] radius", "length", "smallest radius, > 0"},
                        {"radius_max", "radius_min", "length", "largest radius, >= radius_min"},
                        {"density", "0", "mass/length^3", "> 0: mass = density 4/3 pi r^3 (else the uniform mass)"},
                        {"velocity", "[0, 0, 0]", "length/time", "initial velocity of every grain"}}},
       .read = [](Keys& r, const SceneDesc&) -> GeneratorDesc {
         GrainLatticeDesc d;
         if (auto v = r.maybe_numbers("counts", Range{1.0, 1e6, false, false})) {
           if (v->size() != 3) r.fail("counts", "expected 3 integers");
           for (int c = 0; c < 3; ++c) {
             if ((*v)[static_cast<std::size_t>(c)] != std::floor((*v)[static_cast<std::size_t>(c)]))
               r.fail("counts", "expected whole numbers");
             d.counts[static_cast<std::size_t>(c)] = static_cast<std::int64_t>((*v)[static_cast<std::size_t>(c)]);
           }
         }
         d.min = r.vec3("min", d.min);
         d.spacing = r.number("spacing", d.spacing, kPositive);
         d.jitter = r.number("jitter", d.jitter, Range{0.0, 1.0, false, true});
         d.radius_min = r.number("radius_min", 0.0, kPositive);
         d.radius_max = r.number("radius_max", d.radius_min, kPositive);
         if (r.has("radius_max") && !r.has("radius_min")) r.fail("radius_max", "expected radius_min with it");
         if (d.radius_max < d.radius_min) r.fail("radius_max", "expected a number >= radius_min");
         d.density = r.number("density", 0.0, kPositive);
         d.velocity = r.vec3("velocity", d.velocity);
         return d;
       }});
}
