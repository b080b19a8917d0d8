#include "partix/io/particle_file.hpp"

#include <filesystem>

#include "particle_file_read.hpp"
#include "partix/core/error.hpp"
#include "partix/plugin/keys.hpp"

namespace partix {
namespace detail {

std::vector<Attr> readable_scalars() {
  std::vector<Attr> out;
  for (int k = 0; k < attr_count(); ++k) {
    const Attr a = static_cast<Attr>(k);
    const AttrInfo& info = attr_info(a);
    if (a != Attr::Mass && info.scene_values && info.components == 1 && info.type == AttrType::F64) out.push_back(a);
  }
  return out;
}

void check_columns(const ParticleColumns& c, const std::string& path) {
  for (std::size_t i = 0; i < c.mass.size(); ++i)
    if (!(c.mass[i] > 0.0))
      throw SceneError(path + ": particle " + std::to_string(i) + ": mass " + format_number(c.mass[i]) +
                       " (expected > 0)");
  for (const auto& [a, v] : c.scalars) {
    if (!attr_info(a).positive) continue;
    for (std::size_t i = 0; i < v.size(); ++i)
      if (!(v[i] > 0.0))
        throw SceneError(path + ": particle " + std::to_string(i) + ": " + std::string(attr_info(a).name) + " " +
                         format_number(v[i]) + " (expected > 0)");
  }
}

}  // namespace detail

ParticleColumns read_particle_file(const std::string& path, ParticleFileFormat format,
                                   const std::vector<int>& part_types) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status))
    throw SceneError(path + ": no such file" +
                     (ec && ec != std::errc::no_such_file_or_directory ? " (" + ec.message() + ")" : ""));
  if (!std::filesystem::is_regular_file(status)) throw SceneError(path + ": not a regular file");
  if (format == ParticleFileFormat::Auto) {
    const std::string ext = std::filesystem::path(path).extension().string();
    if (ext == ".hdf5" || ext == ".h5" || ext == ".hdf")
      format = ParticleFileFormat::Hdf5;
    else if (ext == ".csv")
      format = ParticleFileFormat::Csv;
    else
      throw SceneError(path + ": cannot tell the format from the extension '" + ext +
                       "' (expected .hdf5, .h5, .hdf or .csv, or give format = \"hdf5\" or \"csv\")");
  }
  if (format == ParticleFileFormat::Csv && !part_types.empty())
    throw SceneError(path + ": only HDF5 files have part types (part_types is for PartTypeK groups)");
  return format == ParticleFileFormat::Hdf5 ? detail::read_hdf5(path, part_types) : detail::read_csv(path);
}

}  // namespace partix
