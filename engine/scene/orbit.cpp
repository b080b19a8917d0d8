#include "partix/scene/orbit.hpp"

#include <cmath>

#include "partix/forces/central_attractor.hpp"
#include "partix/plugin/registry.hpp"
#include "partix/scene/scene_desc.hpp"

namespace partix {

void OrbitDesc::masses(const SceneDesc& s, std::vector<double>& out) const {
  out.push_back(mass.value_or(s.system.uniform_mass));
}

void OrbitDesc::place(PlaceContext& c) const {
  // Pericentre distance a(1-e), speed from the vis-viva equation.
  const double rp = semi_major_axis * (1.0 - eccentricity);
  const double vp = std::sqrt(gm * (1.0 + eccentricity) / rp);
  c.place(center + Vec3{rp, 0.0, 0.0}, {0.0, vp, 0.0}, mass, std::nullopt, false);
}

}  // namespace partix

PARTIX_PLUGIN(generator_orbit) {
  using namespace partix;
  registry.generators.add(
      {.doc = {.name = "orbit",
               .summary = "one body on a Kepler orbit, at pericentre on +x of the centre, moving +y",
               .keys = {{"semi_major_axis", "1", "length", "> 0"},
                        {"eccentricity", "0", "", "in [0, 1)"},
                        {"gm", "the first central attractor's", "length^3/time^2", "> 0"},
                        {"center", "the first central attractor's", "length", ""},
                        {"mass", "uniform", "mass", "> 0"}}},
       .read = [](Keys& r, const SceneDesc& s) -> GeneratorDesc {
         OrbitDesc d;
         // The orbit follows the scene's attractor unless told otherwise.
         for (const ForceDesc& f : s.forces)
           if (const auto* c = f.get_if<CentralAttractorDesc>()) {
             d.gm = c->gm;
             d.center = c->center;
             break;
           }
         d.semi_major_axis = r.number("semi_major_axis", d.semi_major_axis, kPositive);
         d.eccentricity = r.number("eccentricity", d.eccentricity, Range{0.0, 1.0, false, true});
         d.gm = r.number("gm", d.gm, kPositive);
         d.center = r.vec3("center", d.center);
         d.mass = r.maybe_number("mass", kPositive);
         return d;
       }});
}
