#include "partix/scene/fluid_block.hpp"

#include <cmath>

#include "partix/core/particle_store.hpp"
#include "partix/plugin/keys.hpp"
#include "partix/plugin/registry.hpp"
#include "partix/scene/scene_desc.hpp"

namespace partix {

std::array<std::int64_t, 3> FluidBlockDesc::counts() const {
  std::array<std::int64_t, 3> c{};
  // A hair of tolerance: a box of exactly k spacings holds k sites, not k - 1.
  for (int d = 0; d < 3; ++d)
    c[static_cast<std::size_t>(d)] = static_cast<std::int64_t>(std::floor((max[d] - min[d]) / spacing + 1e-9));
  return c;
}

void FluidBlockDesc::masses(const SceneDesc& s, std::vector<double>& out) const {
  out.push_back(density > 0.0 ? density * spacing * spacing * spacing : s.system.uniform_mass);
}

void FluidBlockDesc::place(PlaceContext& c) const {
  const auto k = counts();
  const std::optional<double> mass =
      density > 0.0 ? std::optional<double>(density * spacing * spacing * spacing) : std::nullopt;
  for (std::int64_t iz = 0; iz < k[2]; ++iz)
    for (std::int64_t iy = 0; iy < k[1]; ++iy)
      for (std::int64_t ix = 0; ix < k[0]; ++ix)
        c.place({min.x + spacing * (0.5 + static_cast<double>(ix)), min.y + spacing * (0.5 + static_cast<double>(iy)),
                 min.z + spacing * (0.5 + static_cast<double>(iz))},
                velocity, mass);
}

}  // namespace partix

PARTIX_PLUGIN(generator_fluid_block) {
  using namespace partix;
  registry.generators.add(
      {.doc = {.name = "fluid_block",
               .summary = "a block of liquid: particles on a cubic lattice filling a box (for pbf)",
               .keys = {{"min", "[0, 0, 0]", "length", "lower corner of the block"},
                        {"max", "[1, 1, 1]", "length", "upper corner, at least one spacing above min on every axis"},
                        {"spacing", "0.1", "length", "lattice spacing, > 0"},
                        {"density", "unset", "mass/length^3", "> 0: mass = density spacing^3 (else the uniform mass)"},
                        {"velocity", "[0, 0, 0]", "length/time", "initial velocity of every particle"}}},
       .read = [](Keys& r, const SceneDesc&) -> GeneratorDesc {
         FluidBlockDesc d;
         d.min = r.vec3("min", d.min);
         d.max = r.vec3("max", d.max);
         r.require_ordered("max", d.min, d.max);
         d.spacing = r.number("spacing", d.spacing, kPositive);
         for (int c = 0; c < 3; ++c)
           if (d.max[c] - d.min[c] < d.spacing)
             r.fail("spacing", "expected at most the block's smallest side (" +
                                   format_number(std::min({d.max.x - d.min.x, d.max.y - d.min.y, d.max.z - d.min.z})) +
                                   ")");
         double sites = 1.0;  // in double: a tiny spacing must not overflow the count
         for (int c = 0; c < 3; ++c) sites *= std::floor((d.max[c] - d.min[c]) / d.spacing + 1e-9);
         if (sites > 2e9) r.fail("spacing", "expected at most 2e9 particles in the block, not " + format_number(sites));
         d.density = r.number("density", 0.0, kPositive);
         d.velocity = r.vec3("velocity", d.velocity);
         return d;
       }});
}
