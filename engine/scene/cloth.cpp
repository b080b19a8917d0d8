#include "partix/scene/cloth.hpp"

#include <cmath>

#include "partix/forces/springs.hpp"
#include "partix/plugin/registry.hpp"
#include "partix/scene/scene_desc.hpp"

namespace partix {

void ClothDesc::masses(const SceneDesc& s, std::vector<double>& out) const {
  out.push_back(mass.value_or(s.system.uniform_mass));
}

void ClothDesc::place(PlaceContext& c) const {
  const int n = count;
  const double h = size / (n - 1);
  std::vector<std::uint32_t> id(static_cast<std::size_t>(n) * n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const bool pinned = pin_corners && j == n - 1 && (i == 0 || i == n - 1);
      id[j * n + i] =
          static_cast<std::uint32_t>(c.place(origin + Vec3{i * h, j * h, 0.0}, {}, mass, std::nullopt, pinned));
    }
  // (di, dj) offsets of each spring family from particle (i, j).
  struct Family {
    int di, dj;
    double ks;
  };
  const Family families[] = {{1, 0, stiffness},        {0, 1, stiffness},      {1, 1, shear_stiffness},
                             {-1, 1, shear_stiffness}, {2, 0, bend_stiffness}, {0, 2, bend_stiffness}};
  for (const Family& f : families)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const int i2 = i + f.di, j2 = j + f.dj;
        if (i2 < 0 || i2 >= n || j2 >= n) continue;
        const double rest = h * std::sqrt(static_cast<double>(f.di * f.di + f.dj * f.dj));
        c.springs.push_back({id[j * n + i], id[j2 * n + i2], rest, f.ks, damping});
      }
}

}  // namespace partix

PARTIX_PLUGIN(generator_cloth) {
  using namespace partix;
  registry.generators.add(
      {.doc = {.name = "cloth",
               .summary = "a square mass-spring cloth (structural, shear and bending springs) pinned at two corners",
               .keys = {{"count", "20", "", "particles per side, >= 2 (count^2, row by row from the origin corner)"},
                        {"size", "1", "length", "side, > 0; the cloth lies in z = origin.z along +x and +y"},
                        {"origin", "[0, 0, 0]", "length", "corner particle"},
                        {"mass", "uniform", "mass", "per particle, > 0"},
                        {"stiffness", "1000", "force/length", "structural springs (grid neighbours), > 0"},
                        {"shear_stiffness", "100", "force/length", "diagonal springs, >= 0"},
                        {"bend_stiffness", "10", "force/length", "springs to the second neighbour along x and y, >= 0"},
                        {"damping", "0", "force*time/length", "kd of every spring, >= 0"},
                        {"pin_corners", "true", "", "pin the two corners of the far (+y) edge"}}},
       .read = [](Keys& r, const SceneDesc&) -> GeneratorDesc {
         ClothDesc d;
         d.count = static_cast<int>(r.integer("count", d.count, 2, 40'000));
         d.size = r.number("size", d.size, kPositive);
         d.origin = r.vec3("origin", d.origin);
         d.mass = r.maybe_number("mass", kPositive);
         d.stiffness = r.number("stiffness", d.stiffness, kPositive);
         d.shear_stiffness = r.number("shear_stiffness", d.shear_stiffness, kNonNegative);
         d.bend_stiffness = r.number("bend_stiffness", d.bend_stiffness, kNonNegative);
         d.damping = r.number("damping", d.damping, kNonNegative);
         d.pin_corners = r.boolean("pin_corners", d.pin_corners);
         return d;
       }});
}
