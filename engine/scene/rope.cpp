#include "partix/scene/rope.hpp"

#include "partix/forces/springs.hpp"
#include "partix/plugin/registry.hpp"
#include "partix/scene/scene_desc.hpp"

namespace partix {

void RopeDesc::masses(const SceneDesc& s, std::vector<double>& out) const {
  out.push_back(mass.value_or(s.system.uniform_mass));
}

void RopeDesc::place(PlaceContext& c) const {
  const Vec3 step = (end - start) * (1.0 / (count - 1));
  const double rest = norm(step);
  std::size_t prev = 0;
  for (int k = 0; k < count; ++k) {
    const bool pinned = (k == 0 && pin_start) || (k == count - 1 && pin_end);
    const std::size_t i = c.place(start + step * k, {}, mass, std::nullopt, pinned);
    if (k > 0)
      c.springs.push_back({static_cast<std::uint32_t>(prev), static_cast<std::uint32_t>(i), rest, stiffness, damping});
    prev = i;
  }
}

}  // namespace partix

PARTIX_PLUGIN(generator_rope) {
  using namespace partix;
  registry.generators.add(
      {.doc = {.name = "rope",
               .summary = "a mass-spring rope: particles on a segment, springs between neighbours",
               .keys = {{"count", "20", "", "particles, >= 2"},
                        {"start", "[0, 0, 0]", "length", "first end point"},
                        {"end", "[1, 0, 0]", "length", "second end point; springs rest at the initial spacing"},
                        {"mass", "uniform", "mass", "per particle, > 0"},
                        {"stiffness", "1000", "force/length", "ks, > 0"},
                        {"damping", "1", "force*time/length", "kd along each spring, >= 0"},
                        {"pin_start", "true", "", "pin the first particle"},
                        {"pin_end", "false", "", "pin the last particle"}}},
       .read = [](Keys& r, const SceneDesc&) -> GeneratorDesc {
         RopeDesc d;
         d.count = static_cast<int>(r.integer("count", d.count, 2, 2'000'000'000));
         d.start = r.vec3("start", d.start);
         d.end = r.vec3("end", d.end);
         if (d.start == d.end) r.fail("end", "expected an end point different from start");
         d.mass = r.maybe_number("mass", kPositive);
         d.stiffness = r.number("stiffness", d.stiffness, kPositive);
         d.damping = r.number("damping", d.damping, kNonNegative);
         d.pin_start = r.boolean("pin_start", d.pin_start);
         d.pin_end = r.boolean("pin_end", d.pin_end);
         return d;
       }});
}
