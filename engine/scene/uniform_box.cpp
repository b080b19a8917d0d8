#include "partix/scene/uniform_box.hpp"

#include <cmath>

#include "partix/core/parallel.hpp"
#include "partix/core/particle_store.hpp"
#include "partix/plugin/registry.hpp"
#include "partix/scene/scene_desc.hpp"

namespace partix {

void UniformBoxDesc::masses(const SceneDesc& s, std::vector<double>& out) const {
  out.push_back(s.system.uniform_mass);
}

void UniformBoxDesc::place(PlaceContext& c) const {
  ParticleStore& st = c.store;
  const auto n = static_cast<std::size_t>(count);
  const std::size_t first = st.add(n);
  double* x = st.vec(Attr::Position);
  double* v = st.vec(Attr::Velocity);
  const std::size_t sd = st.stride();
  parallel_for(n, kElementGrain, [&](std::size_t b, std::size_t e) {
    for (std::size_t k = b; k < e; ++k) {
      Rng rng(c.seed, c.stream, k);
      const std::size_t i = first + k;
      for (int d = 0; d < 3; ++d)
        x[d * sd + i] = (d == 2 && dimensions == 2) ? 0.5 * (min.z + max.z) : rng.uniform(min[d], max[d]);
      const double phi = 2.0 * 3.141592653589793 * rng.uniform();
      const double cz = dimensions == 2 ? 0.0 : rng.uniform(-1.0, 1.0), sz = std::sqrt(1.0 - cz * cz);
      const double u[3] = {sz * std::cos(phi), sz * std::sin(phi), cz};
      for (int d = 0; d < 3; ++d) v[d * sd + i] = speed * u[d] + velocity[d];
    }
  });
}

}  // namespace partix

PARTIX_PLUGIN(generator_uniform_box) {
  using namespace partix;
  registry.generators.add(
      {.doc = {.name = "uniform_box",
               .summary = "particles uniform in a box, moving at one speed in random directions",
               .keys = {{"count", "1000", "", "particles, >= 1"},
                        {"min", "[0, 0, 0]", "length", "lower corner"},
                        {"max", "[1, 1, 1]", "length", "upper corner, above min on the first `dimensions` axes"},
                        {"speed", "1", "length/time", "speed of each particle, >= 0"},
                        {"velocity", "[0, 0, 0]", "length/time", "added to every particle"},
                        {"dimensions", "3", "", "2: in the x-y plane at the box's mid z, headings in that plane"}}},
       .read = [](Keys& r, const SceneDesc&) -> GeneratorDesc {
         UniformBoxDesc d;
         d.count = r.integer("count", d.count, 1, 2'000'000'000);
         d.min = r.vec3("min", d.min);
         d.max = r.vec3("max", d.max);
         d.dimensions = static_cast<int>(r.integer("dimensions", d.dimensions, 2, 3));
         for (int c = 0; c < d.dimensions; ++c)
           if (!(d.min[c] < d.max[c])) r.fail("max", "expected every component of the minimum below the maximum");
         d.speed = r.number("speed", d.speed, kNonNegative);
         d.velocity = r.vec3("velocity", d.velocity);
         return d;
       }});
}
