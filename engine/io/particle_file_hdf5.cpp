// The GADGET-4 HDF5 layout: /Header, /PartTypeK/{Coordinates, Velocities,
// Masses, ParticleIDs, ...}. Float32 files (GADGET's default) are read as
// double: HDF5 converts on read.
#include <algorithm>
#include <cmath>

#include "hdf5_handle.hpp"
#include "particle_file_read.hpp"
#include "partix/io/hdf5.hpp"
#include "partix/plugin/keys.hpp"

namespace partix::detail {
namespace {

struct Reader {
  std::string path;
  [[noreturn]] void fail(const std::string& what) const { throw SceneError(path + ": " + what); }

  bool exists(hid_t parent, const std::string& name) const { return H5Lexists(parent, name.c_str(), H5P_DEFAULT) > 0; }

  // The shape of dataset `where`, which must be numeric.
  std::vector<hsize_t> shape(hid_t d, const std::string& where) const {
    h5::Id space = h5::space_id(H5Dget_space(d));
    const int rank = space.valid() ? H5Sget_simple_extent_ndims(space.get()) : -1;
    if (rank < 0) fail(where + ": cannot read its shape (truncated or corrupt file?)");
    std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
    H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
    h5::Id type = h5::type_id(H5Dget_type(d));
    const H5T_class_t cls = H5Tget_class(type.get());
    if (cls != H5T_FLOAT && cls != H5T_INTEGER) fail(where + ": expected numbers");
    return dims;
  }

  // A dataset of n rows of `width` (1: shape (n), 3: shape (n, 3)) as double.
  std::vector<double> numbers(hid_t group, const std::string& gname, const char* name, std::size_t n, int width) const {
    const std::string where = "/" + gname + "/" + name;
    h5::Id d = h5::dataset_id(H5Dopen2(group, name, H5P_DEFAULT));
    if (!d.valid()) fail(where + ": cannot open (truncated or corrupt file?)");
    const std::vector<hsize_t> dims = shape(d.get(), where);
    const bool ok = width == 1 ? (dims.size() == 1 || (dims.size() == 2 && dims[1] == 1))
                               : (dims.size() == 2 && dims[1] == static_cast<hsize_t>(width));
    if (!ok)
      fail(where + ": expected shape (" + std::to_string(n) + (width == 1 ? "" : ", 3") + "), got " + describe(dims));
    if (dims[0] != n)
      fail(where + ": " + std::to_string(dims[0]) +
           " rows, but the group's Coordinates (or Header NumPart_ThisFile) say " + std::to_string(n));
    std::vector<double> v(n * static_cast<std::size_t>(width));
    if (n > 0 && H5Dread(d.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0)
      fail(where + ": cannot read (truncated or corrupt file?)");
    for (std::size_t i = 0; i < v.size(); ++i)
      if (!std::isfinite(v[i]))
        fail(where + ": row " + std::to_string(i / static_cast<std::size_t>(width)) + " is not finite (" +
             format_number(v[i]) + ")");
    return v;
  }

  // 64-bit ids read as integers (a double holds only 53 bits).
  std::vector<std::uint64_t> ids(hid_t group, const std::string& gname, std::size_t n) const {
    const std::string where = "/" + gname + "/ParticleIDs";
    h5::Id d = h5::dataset_id(H5Dopen2(group, "ParticleIDs", H5P_DEFAULT));
    if (!d.valid()) fail(where + ": cannot open (truncated or corrupt file?)");
    const std::vector<hsize_t> dims = shape(d.get(), where);
    if (dims.size() != 1 || dims[0] != n)
      fail(where + ": expected shape (" + std::to_string(n) + "), got " + describe(dims));
    std::vector<std::uint64_t> v(n);
    if (n > 0 && H5Dread(d.get(), H5T_NATIVE_UINT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0)
      fail(where + ": cannot read (truncated or corrupt file?)");
    return v;
  }

  static std::string describe(const std::vector<hsize_t>& dims) {
    std::string s = "(";
    for (std::size_t k = 0; k < dims.size(); ++k) s += (k ? ", " : "") + std::to_string(dims[k]);
    return s + ")";
  }

  std::vector<double> header_array(hid_t file, const char* name) const {
    std::vector<double> v;
    if (!exists(file, "Header") || H5Aexists_by_name(file, "Header", name, H5P_DEFAULT) <= 0) return v;
    h5::Id a = h5::attr_id(H5Aopen_by_name(file, "Header", name, H5P_DEFAULT, H5P_DEFAULT));
    h5::Id space = h5::space_id(H5Aget_space(a.get()));
    const hssize_t count = H5Sget_simple_extent_npoints(space.get());
    if (count < 0) fail(std::string("/Header ") + name + ": cannot read");
    v.resize(static_cast<std::size_t>(count));
    if (H5Aread(a.get(), H5T_NATIVE_DOUBLE, v.data()) < 0) fail(std::string("/Header ") + name + ": cannot read");
    return v;
  }
};

}  // namespace

ParticleColumns read_hdf5(const std::string& path, const std::vector<int>& part_types) {
  h5::quiet();
  const Reader r{path};
  if (H5Fis_hdf5(path.c_str()) <= 0) r.fail("not an HDF5 file (truncated, or another format)");
  h5::Id f = h5::file_id(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT));
  if (!f.valid()) r.fail("cannot open as HDF5 (truncated or corrupt file?)");
  const std::vector<double> numpart = r.header_array(f.get(), "NumPart_ThisFile");
  const std::vector<double> mass_table = r.header_array(f.get(), "MassTable");
  const std::vector<double> time = r.header_array(f.get(), "Time");
  std::vector<int> types = part_types;
  if (types.empty())
    for (int k = 0; k < 6; ++k)
      if (r.exists(f.get(), "PartType" + std::to_string(k))) types.push_back(k);
  if (types.empty()) r.fail("no /PartType0 ... /PartType5 group (expected the GADGET-4 layout)");
  ParticleColumns out;
  if (time.size() == 1) out.time = time[0];
  const std::vector<Attr> scalars = readable_scalars();
  std::vector<std::vector<double>> scalar_values(scalars.size());
  std::vector<bool> scalar_seen(scalars.size(), false);
  bool any_velocity = false, all_velocity = true, masses_per_particle = false;
  std::vector<double> uniform;  // per type
  std::size_t first = 0;
  for (int k : types) {
    const std::string g = "PartType" + std::to_string(k);
    if (!r.exists(f.get(), g)) r.fail("no group /" + g + " (part_types asks for it)");
    h5::Id grp = h5::group_id(H5Gopen2(f.get(), g.c_str(), H5P_DEFAULT));
    if (!grp.valid()) r.fail("/" + g + ": cannot open (truncated or corrupt file?)");
    if (!r.exists(grp.get(), "Coordinates")) r.fail("/" + g + "/Coordinates: missing (the positions are required)");
    std::size_t n = 0;
    {
      h5::Id d = h5::dataset_id(H5Dopen2(grp.get(), "Coordinates", H5P_DEFAULT));
      if (!d.valid()) r.fail("/" + g + "/Coordinates: cannot open (truncated or corrupt file?)");
      const std::vector<hsize_t> dims = r.shape(d.get(), "/" + g + "/Coordinates");
      if (dims.size() != 2 || dims[1] != 3)
        r.fail("/" + g + "/Coordinates: expected shape (N, 3), got " + Reader::describe(dims));
      // A dataset's extent costs nothing on disk: refuse what no memory holds.
      if (dims[0] > (std::size_t{1} << 36))
        r.fail("/" + g + "/Coordinates: " + std::to_string(dims[0]) + " rows (more than partix can hold)");
      n = static_cast<std::size_t>(dims[0]);
    }
    if (n == 0) continue;  // GADGET files keep empty groups
    out.types.insert(out.types.end(), n, static_cast<std::uint8_t>(k));
    if (numpart.size() == 6 && numpart[static_cast<std::size_t>(k)] != static_cast<double>(n))
      r.fail("/Header NumPart_ThisFile[" + std::to_string(k) +
             "] = " + format_number(numpart[static_cast<std::size_t>(k)]) + " but /" + g + "/Coordinates has " +
             std::to_string(n) + " rows");
    const std::vector<double> x = r.numbers(grp.get(), g, "Coordinates", n, 3);
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t c = 0; c < 3; ++c) out.position[c].push_back(x[3 * i + c]);
    if (r.exists(grp.get(), "Velocities")) {
      any_velocity = true;
      const std::vector<double> v = r.numbers(grp.get(), g, "Velocities", n, 3);
      for (std::size_t i = 0; i < n; ++i)
        for (std::size_t c = 0; c < 3; ++c) out.velocity[c].push_back(v[3 * i + c]);
    } else {
      all_velocity = false;
      for (std::size_t c = 0; c < 3; ++c) out.velocity[c].resize(out.velocity[c].size() + n, 0.0);
    }
    if (r.exists(grp.get(), "Masses")) {
      const std::vector<double> m = r.numbers(grp.get(), g, "Masses", n, 1);
      out.mass.insert(out.mass.end(), m.begin(), m.end());
      masses_per_particle = true;
    } else {
      const double mt = mass_table.size() == 6 ? mass_table[static_cast<std::size_t>(k)] : 0.0;
      if (!(mt > 0.0))
        r.fail("/" + g + ": no Masses dataset and /Header MassTable[" + std::to_string(k) + "] = " + format_number(mt) +
               " (expected one of them to give the mass)");
      out.mass.resize(out.mass.size() + n, mt);
      uniform.push_back(mt);
    }
    if (r.exists(grp.get(), "ParticleIDs")) {
      const std::vector<std::uint64_t> id = r.ids(grp.get(), g, n);
      out.ids.insert(out.ids.end(), id.begin(), id.end());
    }
    for (std::size_t s = 0; s < scalars.size(); ++s) {
      const std::string name = hdf5_dataset_name(scalars[s]);
      if (r.exists(grp.get(), name)) {
        if (!scalar_seen[s] && first > 0)
          r.fail("/" + g + "/" + name + ": present here but not in the groups read before (expected in all or none)");
        scalar_seen[s] = true;
        const std::vector<double> v = r.numbers(grp.get(), g, name.c_str(), n, 1);
        scalar_values[s].insert(scalar_values[s].end(), v.begin(), v.end());
      } else if (scalar_seen[s]) {
        r.fail("/" + g + "/" + name + ": missing here but present in the groups read before");
      }
    }
    first += n;
  }
  out.n = first;
  if (std::all_of(out.types.begin(), out.types.end(), [](std::uint8_t t) { return t == 1; })) out.types.clear();
  if (any_velocity && !all_velocity) {
    // Some groups at rest: their zeros stand.
  } else if (!any_velocity) {
    for (auto& v : out.velocity) v.clear();
  }
  // One mass for everything: no per-particle array.
  if (!masses_per_particle && !uniform.empty() &&
      std::all_of(uniform.begin(), uniform.end(), [&](double m) { return m == uniform[0]; })) {
    out.uniform_mass = uniform[0];
    out.mass.clear();
  }
  if (out.ids.size() != out.n) out.ids.clear();
  for (std::size_t s = 0; s < scalars.size(); ++s)
    if (scalar_seen[s]) out.scalars.emplace_back(scalars[s], std::move(scalar_values[s]));
  check_columns(out, path);
  return out;
}

}  // namespace partix::detail
