#include "partix/io/file_generator.hpp"

#include <algorithm>

#include "partix/core/error.hpp"
#include "partix/core/particle_store.hpp"
#include "partix/plugin/keys.hpp"
#include "partix/plugin/registry.hpp"
#include "partix/scene/scene_desc.hpp"

namespace partix {

AttrSet FileGeneratorDesc::attributes() const {
  AttrSet a;
  if (!data) return a;
  for (const auto& [attr, values] : data->scalars) a.insert(attr);
  if (!data->types.empty()) a.insert(Attr::Type);
  return a;
}

// Two values (the extremes) are enough for the plan: one value means one
// uniform mass and no mass array.
void FileGeneratorDesc::masses(const SceneDesc& s, std::vector<double>& out) const {
  if (!data || data->mass.empty()) {
    out.push_back(data && data->uniform_mass ? *data->uniform_mass : s.system.uniform_mass);
    return;
  }
  const auto [lo, hi] = std::minmax_element(data->mass.begin(), data->mass.end());
  out.push_back(*lo);
  out.push_back(*hi);
}

void FileGeneratorDesc::place(PlaceContext& c) const {
  if (!data) throw SceneError("file generator: no data (read_particle_file() was not called)");
  const ParticleColumns& d = *data;
  const bool vel = !d.velocity[0].empty();
  for (std::size_t i = 0; i < d.n; ++i) {
    const Vec3 x{d.position[0][i] + offset.x, d.position[1][i] + offset.y, d.position[2][i] + offset.z};
    const Vec3 v =
        vel ? Vec3{d.velocity[0][i] + velocity.x, d.velocity[1][i] + velocity.y, d.velocity[2][i] + velocity.z}
            : velocity;
    std::optional<double> m;
    if (!d.mass.empty())
      m = d.mass[i];
    else if (d.uniform_mass)
      m = *d.uniform_mass;
    const std::size_t k = c.place(x, v, m);
    for (const auto& [attr, values] : d.scalars) c.store.scalar(attr)[k] = values[i];
    if (!d.types.empty()) c.store.flags(Attr::Type)[k] = d.types[i];
  }
}

}  // namespace partix

PARTIX_PLUGIN(generator_file) {
  using namespace partix;
  registry.generators.add(
      {.doc = {.name = "file",
               .summary = "particles from an HDF5 snapshot (GADGET-4 layout) or a CSV table with a header",
               .keys = {{"path", "(required)", "", "the file, relative to the scene file's folder"},
                        {"format", "\"auto\"", "", "\"hdf5\", \"csv\" or \"auto\" (from the extension)"},
                        {"part_types", "every group", "", "HDF5 PartTypeK groups to read, each in 0..5"},
                        {"offset", "[0, 0, 0]", "length", "added to every position"},
                        {"velocity", "[0, 0, 0]", "length/time", "added to every velocity"}}},
       .read = [](Keys& r, const SceneDesc&) -> GeneratorDesc {
         FileGeneratorDesc d;
         const std::optional<std::string> given = r.maybe_string("path");
         if (!given)
           r.fail("path", "missing required key (expected the file to read: path = \"snap.hdf5\" or \"table.csv\")");
         const std::string path = r.resolve_path(*given);
         const std::string f = r.choice("format", "auto", {"auto", "hdf5", "csv"});
         std::vector<int> types;
         if (auto v = r.maybe_numbers("part_types", Range{0.0, 5.0, false, false})) {
           if (v->empty()) r.fail("part_types", "expected at least one group number in 0..5");
           for (double t : *v) {
             if (t != static_cast<int>(t)) r.fail("part_types", "expected whole numbers in 0..5");
             if (std::find(types.begin(), types.end(), static_cast<int>(t)) != types.end())
               r.fail("part_types", "group " + std::to_string(static_cast<int>(t)) + " listed twice");
             types.push_back(static_cast<int>(t));
           }
         }
         d.offset = r.vec3("offset", d.offset);
         d.velocity = r.vec3("velocity", d.velocity);
         const ParticleFileFormat format = f == "hdf5"  ? ParticleFileFormat::Hdf5
                                           : f == "csv" ? ParticleFileFormat::Csv
                                                        : ParticleFileFormat::Auto;
         d.path = path;
         try {
           d.data = std::make_shared<const ParticleColumns>(read_particle_file(path, format, types));
         } catch (const SceneError& e) {
           r.fail("path", e.what());
         }
         if (d.data->n == 0) r.fail("path", path + ": no particles in the file");
         return d;
       }});
}
