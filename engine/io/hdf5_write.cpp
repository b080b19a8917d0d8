#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <numeric>
#include <vector>

#include "atomic_file.hpp"
#include "hdf5_handle.hpp"
#include "partix/io/hdf5.hpp"

namespace partix {

std::string hdf5_dataset_name(Attr a) {
  switch (a) {
    case Attr::Position:
      return "Coordinates";
    case Attr::Velocity:
      return "Velocities";
    case Attr::Acceleration:
      return "Acceleration";
    case Attr::Mass:
      return "Masses";
    case Attr::Id:
      return "ParticleIDs";
    default:
      break;
  }
  std::string name(attr_info(a).name);
  if (static_cast<int>(a) >= kBuiltinAttrCount) return name;
  // radius -> Radius, some_name -> SomeName
  std::string out;
  bool upper = true;
  for (char c : name) {
    if (c == '_') {
      upper = true;
      continue;
    }
    out += upper ? static_cast<char>(std::toupper(static_cast<unsigned char>(c))) : c;
    upper = false;
  }
  return out;
}

namespace {

// The particles of one PartType group: their store indices, in store
// order (all of them when the scene has one component).
struct Group {
  int type = 1;
  std::vector<std::size_t> index;
};

// Components c (at c * stride) of the group's particles into the N x width
// row-major layout HDF5 readers expect.
template <class T>
void gather(const T* rows, std::size_t stride, int width, const Group& g, std::vector<T>& out) {
  const std::size_t n = g.index.size(), w = static_cast<std::size_t>(width);
  out.resize(w * n);
  oneapi::tbb::parallel_for(oneapi::tbb::blocked_range<std::size_t>(0, n, 1 << 14), [&](const auto& r) {
    for (std::size_t j = r.begin(); j != r.end(); ++j)
      for (std::size_t c = 0; c < w; ++c) out[w * j + c] = rows[c * stride + g.index[j]];
  });
}

std::vector<Group> groups_of(const ParticleStore& s) {
  std::vector<Group> groups;
  if (!s.has(Attr::Type)) {
    groups.push_back({1, std::vector<std::size_t>(s.size())});
    std::iota(groups[0].index.begin(), groups[0].index.end(), std::size_t{0});
    return groups;
  }
  std::vector<std::size_t> by_type[kParticleTypes];
  const std::uint8_t* t = s.flags(Attr::Type);
  for (std::size_t i = 0; i < s.size(); ++i) by_type[std::min<int>(t[i], kParticleTypes - 1)].push_back(i);
  for (int k = 0; k < kParticleTypes; ++k)
    if (!by_type[k].empty()) groups.push_back({k, std::move(by_type[k])});
  if (groups.empty()) groups.push_back({1, {}});
  return groups;
}

// Each group's mass when it is one value (its MassTable entry), else -1.
double group_mass(const ParticleStore& s, const Group& g) {
  if (!s.has(Attr::Mass) || g.index.empty()) return s.uniform_mass();
  const double* m = s.scalar(Attr::Mass);
  const double m0 = m[g.index[0]];
  for (std::size_t i : g.index)
    if (m[i] != m0) return -1.0;
  return m0;
}

void write_header(const h5::Writer& w, hid_t file, const System& sys, const std::vector<Group>& groups,
                  const std::vector<double>& masses, const SnapshotFiles* part) {
  h5::Id h = w.group(file, "Header");
  std::uint64_t counts[6] = {0, 0, 0, 0, 0, 0};
  double mass_table[6] = {0, 0, 0, 0, 0, 0};
  for (std::size_t k = 0; k < groups.size(); ++k) {
    counts[groups[k].type] = groups[k].index.size();
    mass_table[groups[k].type] = masses[k] >= 0.0 ? masses[k] : 0.0;
  }
  // One file of several, one uniform mass: the table holds it for every
  // component of the snapshot, also those this file lacks (readers take the
  // table from file 0).
  if (part && !sys.store().has(Attr::Mass))
    for (int k = 0; k < 6; ++k)
      if (part->total[static_cast<std::size_t>(k)] > 0) mass_table[k] = sys.store().uniform_mass();
  // NumPart_Total already holds 64 bits; GADGET-2 readers add HighWord << 32.
  const std::uint32_t high[6] = {0, 0, 0, 0, 0, 0};
  w.attr(h.get(), "NumPart_ThisFile", H5T_NATIVE_UINT64, H5T_STD_U64LE, {6}, counts);
  w.attr(h.get(), "NumPart_Total", H5T_NATIVE_UINT64, H5T_STD_U64LE, {6}, part ? part->total.data() : counts);
  w.attr(h.get(), "NumPart_Total_HighWord", H5T_NATIVE_UINT32, H5T_STD_U32LE, {6}, high);
  w.attr(h.get(), "MassTable", H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, {6}, mass_table);
  w.attr_f64(h.get(), "Time", sys.time());
  w.attr_f64(h.get(), "Redshift", 0.0);
  w.attr_f64(h.get(), "BoxSize", 0.0);
  w.attr_i32(h.get(), "NumFilesPerSnapshot", part ? part->files : 1);
  w.attr_f64(h.get(), "Omega0", 0.0);
  w.attr_f64(h.get(), "OmegaLambda", 0.0);
  w.attr_f64(h.get(), "HubbleParam", 1.0);
  w.attr_i32(h.get(), "Flag_DoublePrecision", 1);
  w.attr_i32(h.get(), "Flag_Cooling", 0);
  w.attr_i32(h.get(), "Flag_Sfr", 0);
  w.attr_i32(h.get(), "Flag_Feedback", 0);
  w.attr_i32(h.get(), "Flag_StellarAge", 0);
  w.attr_i32(h.get(), "Flag_Metals", 0);
}

void write_parameters(const h5::Writer& w, hid_t file, const System& sys, const Units& u) {
  h5::Id p = w.group(file, "Parameters");
  w.attr_f64(p.get(), "UnitLength_in_cm", u.length_in_cm);
  w.attr_f64(p.get(), "UnitMass_in_g", u.mass_in_g);
  w.attr_f64(p.get(), "UnitVelocity_in_cm_per_s", u.velocity_in_cm_per_s);
  w.attr_i32(p.get(), "ComovingIntegrationOn", 0);
  w.attr_i32(p.get(), "PeriodicBoundariesOn", 0);
  const std::int64_t step = sys.step_index();
  w.attr(p.get(), "PartixStep", H5T_NATIVE_INT64, H5T_STD_I64LE, {}, &step);
}

// One dataset of what a group holds, its shape and HDF5 types.
struct Written {
  std::string name;
  int width = 1;
  hid_t mem = H5T_NATIVE_DOUBLE, file = H5T_IEEE_F64LE;
};

// The datasets of /PartTypeK for one group, returned by name for the
// VTKHDF view. masses: write a Masses dataset (masses differ somewhere).
std::vector<Written> write_group(const h5::Writer& w, hid_t file, const ParticleStore& s, const Group& grp,
                                 bool masses) {
  h5::Id g = w.group(file, ("PartType" + std::to_string(grp.type)).c_str());
  const std::size_t st = s.stride();
  const hsize_t hn = grp.index.size();
  std::vector<Written> written;
  std::vector<double> buf;
  std::vector<std::uint64_t> buf64;
  std::vector<std::uint8_t> buf8;
  auto put = [&](const std::string& name, int width, hid_t mem, hid_t ftype, const void* data) {
    const std::vector<hsize_t> dims = width == 1 ? std::vector<hsize_t>{hn} : std::vector<hsize_t>{hn, 3};
    w.dataset(g.get(), name.c_str(), mem, ftype, dims, data);
    written.push_back({name, width, mem, ftype});
  };
  for (Attr a : s.attributes()) {
    if ((a == Attr::Mass && !masses) || a == Attr::Type) continue;  // the type is the group
    const AttrInfo& info = attr_info(a);
    const std::string name = hdf5_dataset_name(a);
    // A host may register 3-vectors (and scalars) of any element type.
    switch (info.type) {
      case AttrType::F64:
        gather(s.scalar(a), st, info.components, grp, buf);
        put(name, info.components, H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, buf.data());
        break;
      case AttrType::U64:
        gather(a == Attr::Id ? s.ids() : reinterpret_cast<const std::uint64_t*>(s.scalar(a)), st, info.components, grp,
               buf64);
        put(name, info.components, H5T_NATIVE_UINT64, H5T_STD_U64LE, buf64.data());
        break;
      case AttrType::U8:
        gather(s.flags(a), st, info.components, grp, buf8);
        put(name, info.components, H5T_NATIVE_UINT8, H5T_STD_U8LE, buf8.data());
        break;
    }
  }
  if (s.spin()) {
    gather(s.angular_velocity(), st, 3, grp, buf);
    put("AngularVelocity", 3, H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, buf.data());
  }
  return written;
}

// A dataset of the VTKHDF view: a hard link to the one group's dataset, or
// with several groups an HDF5 virtual dataset that concatenates them (in
// PartType order, as Points), so nothing is copied either way.
void view_of(const h5::Writer& w, hid_t file, const std::vector<Group>& groups, const Written& d,
             const std::string& target) {
  if (groups.size() == 1) {
    w.hard_link(file, ("/PartType" + std::to_string(groups[0].type) + "/" + d.name).c_str(), target.c_str());
    return;
  }
  hsize_t total = 0;
  for (const Group& g : groups) total += g.index.size();
  const int rank = d.width == 1 ? 1 : 2;
  const hsize_t dims[2] = {total, 3};
  h5::Id vspace = h5::space_id(H5Screate_simple(rank, dims, nullptr));
  h5::Id dcpl = h5::plist_id(H5Pcreate(H5P_DATASET_CREATE));
  hsize_t offset = 0;
  for (const Group& g : groups) {
    const hsize_t n = g.index.size();
    const hsize_t start[2] = {offset, 0}, count[2] = {n, 3};
    h5::Id src = h5::space_id(H5Screate_simple(rank, count, nullptr));
    const std::string source = "/PartType" + std::to_string(g.type) + "/" + d.name;
    if (H5Sselect_hyperslab(vspace.get(), H5S_SELECT_SET, start, nullptr, count, nullptr) < 0 ||
        H5Pset_virtual(dcpl.get(), vspace.get(), ".", source.c_str(), src.get()) < 0)
      w.fail("cannot map " + source + " into " + target);
    offset += n;
  }
  h5::Id space = h5::space_id(H5Screate_simple(rank, dims, nullptr));
  h5::Id ds =
      h5::dataset_id(H5Dcreate2(file, target.c_str(), d.file, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT));
  if (!ds.valid() || !ds.close()) w.fail("cannot create " + target);
}

// VTKHDF 1.0 UnstructuredGrid: one VTK_VERTEX cell per particle.
void write_vtkhdf(const h5::Writer& w, hid_t file, const std::vector<Group>& groups,
                  const std::vector<Written>& datasets) {
  std::size_t n = 0;
  for (const Group& g : groups) n += g.index.size();
  h5::Id v = w.group(file, "VTKHDF");
  const std::int64_t version[2] = {1, 0};
  w.attr(v.get(), "Version", H5T_NATIVE_INT64, H5T_STD_I64LE, {2}, version);
  w.attr_string(v.get(), "Type", "UnstructuredGrid");
  const std::int64_t count = static_cast<std::int64_t>(n);
  for (const char* name : {"NumberOfPoints", "NumberOfCells", "NumberOfConnectivityIds"})
    w.dataset(v.get(), name, H5T_NATIVE_INT64, H5T_STD_I64LE, {1}, &count);
  std::vector<std::int64_t> ids(n + 1);
  std::iota(ids.begin(), ids.end(), std::int64_t{0});
  w.dataset(v.get(), "Connectivity", H5T_NATIVE_INT64, H5T_STD_I64LE, {n}, ids.data());
  w.dataset(v.get(), "Offsets", H5T_NATIVE_INT64, H5T_STD_I64LE, {n + 1}, ids.data());
  const std::vector<std::uint8_t> types(n, 1);  // VTK_VERTEX
  w.dataset(v.get(), "Types", H5T_NATIVE_UINT8, H5T_STD_U8LE, {n}, types.data());
  h5::Id pd = w.group(v.get(), "PointData");
  for (const Written& d : datasets)
    view_of(w, file, groups, d, d.name == "Coordinates" ? "/VTKHDF/Points" : "/VTKHDF/PointData/" + d.name);
  if (groups.size() > 1) {
    // Which component each point is, for colouring in ParaView.
    std::vector<std::uint8_t> t;
    for (const Group& g : groups) t.insert(t.end(), g.index.size(), static_cast<std::uint8_t>(g.type));
    w.dataset(pd.get(), "PartType", H5T_NATIVE_UINT8, H5T_STD_U8LE, {n}, t.data());
  }
}

}  // namespace

void write_snapshot_hdf5(const System& sys, const std::string& path, const Units& units, const SnapshotFiles* part) {
  h5::quiet();
  const std::string tmp = path + ".tmp";
  const h5::Writer w(path);
  const ParticleStore& s = sys.store();
  const std::vector<Group> groups = groups_of(s);
  std::vector<double> masses;
  bool differ = false;
  for (const Group& g : groups) differ |= (masses.emplace_back(group_mass(s, g)) < 0.0);
  // Masses in every group when they differ within any (so the VTKHDF view
  // has one Masses array), else each group's MassTable entry.
  // One file of several: Masses wherever there is a mass array, as another
  // file's MassTable could differ (a group this file lacks, a mass that
  // differs elsewhere); one uniform mass is the same in every file.
  differ = differ || (part && s.has(Attr::Mass));
  if (differ) masses.assign(groups.size(), -1.0);
  try {
    h5::Id f = h5::file_id(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT));
    if (!f.valid()) throw OutputError(path + ": write failed (cannot create " + tmp + ")");
    write_header(w, f.get(), sys, groups, masses, part);
    write_parameters(w, f.get(), sys, units);
    // Every group holds the same datasets (the same attributes, Masses in
    // all or none): the view takes the first group's list.
    std::vector<Written> datasets;
    for (const Group& g : groups) {
      std::vector<Written> here = write_group(w, f.get(), s, g, differ);
      if (datasets.empty()) datasets = std::move(here);
    }
    write_vtkhdf(w, f.get(), groups, datasets);
    if (H5Fflush(f.get(), H5F_SCOPE_GLOBAL) < 0 || !f.close()) w.fail("cannot flush");
  } catch (...) {
    std::remove(tmp.c_str());
    throw;
  }
  detail::commit_temporary(tmp, path);
}

}  // namespace partix
