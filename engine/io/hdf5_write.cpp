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

// SoA rows (component c at c * stride) into the N x 3 row-major layout
// HDF5 readers expect.
template <class T>
void interleave(const T* rows, std::size_t stride, std::size_t n, std::vector<T>& out) {
  out.resize(3 * n);
  oneapi::tbb::parallel_for(oneapi::tbb::blocked_range<std::size_t>(0, n, 1 << 14), [&](const auto& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i)
      for (std::size_t c = 0; c < 3; ++c) out[3 * i + c] = rows[c * stride + i];
  });
}

void write_header(const h5::Writer& w, hid_t file, const System& sys, std::uint64_t n, double uniform_mass) {
  h5::Id h = w.group(file, "Header");
  const std::uint64_t counts[6] = {0, n, 0, 0, 0, 0};
  // NumPart_Total already holds 64 bits; GADGET-2 readers add HighWord << 32.
  const std::uint32_t high[6] = {0, 0, 0, 0, 0, 0};
  const double mass_table[6] = {0, uniform_mass, 0, 0, 0, 0};
  w.attr(h.get(), "NumPart_ThisFile", H5T_NATIVE_UINT64, H5T_STD_U64LE, {6}, counts);
  w.attr(h.get(), "NumPart_Total", H5T_NATIVE_UINT64, H5T_STD_U64LE, {6}, counts);
  // GADGET-2 readers rebuild 64-bit totals from two 32-bit words.
  w.attr(h.get(), "NumPart_Total_HighWord", H5T_NATIVE_UINT32, H5T_STD_U32LE, {6}, high);
  w.attr(h.get(), "MassTable", H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, {6}, mass_table);
  w.attr_f64(h.get(), "Time", sys.time());
  w.attr_f64(h.get(), "Redshift", 0.0);
  w.attr_f64(h.get(), "BoxSize", 0.0);
  w.attr_i32(h.get(), "NumFilesPerSnapshot", 1);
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

// The datasets of /PartType1, returned by name for the VTKHDF links.
std::vector<std::string> write_particles(const h5::Writer& w, hid_t file, const ParticleStore& s, bool masses) {
  h5::Id g = w.group(file, "PartType1");
  const std::size_t n = s.size(), st = s.stride();
  const hsize_t hn = n;
  std::vector<std::string> written;
  std::vector<double> buf;
  std::vector<std::uint64_t> buf64;
  std::vector<std::uint8_t> buf8;
  for (Attr a : s.attributes()) {
    if (a == Attr::Mass && !masses) continue;
    const AttrInfo& info = attr_info(a);
    const std::string name = hdf5_dataset_name(a);
    if (info.components == 3) {
      // A host may register 3-vectors of any element type.
      switch (info.type) {
        case AttrType::F64:
          interleave(s.scalar(a), st, n, buf);
          w.dataset(g.get(), name.c_str(), H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, {hn, 3}, buf.data());
          break;
        case AttrType::U64:
          interleave(reinterpret_cast<const std::uint64_t*>(s.scalar(a)), st, n, buf64);
          w.dataset(g.get(), name.c_str(), H5T_NATIVE_UINT64, H5T_STD_U64LE, {hn, 3}, buf64.data());
          break;
        case AttrType::U8:
          interleave(s.flags(a), st, n, buf8);
          w.dataset(g.get(), name.c_str(), H5T_NATIVE_UINT8, H5T_STD_U8LE, {hn, 3}, buf8.data());
          break;
      }
    } else if (a == Attr::Id) {
      w.dataset(g.get(), name.c_str(), H5T_NATIVE_UINT64, H5T_STD_U64LE, {hn}, s.ids());
    } else {
      switch (info.type) {
        case AttrType::F64:
          w.dataset(g.get(), name.c_str(), H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, {hn}, s.scalar(a));
          break;
        case AttrType::U64:
          w.dataset(g.get(), name.c_str(), H5T_NATIVE_UINT64, H5T_STD_U64LE, {hn}, s.scalar(a));
          break;
        case AttrType::U8:
          w.dataset(g.get(), name.c_str(), H5T_NATIVE_UINT8, H5T_STD_U8LE, {hn}, s.flags(a));
          break;
      }
    }
    written.push_back(name);
  }
  if (s.spin()) {
    interleave(s.angular_velocity(), st, n, buf);
    w.dataset(g.get(), "AngularVelocity", H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, {hn, 3}, buf.data());
    written.emplace_back("AngularVelocity");
  }
  return written;
}

// VTKHDF 1.0 UnstructuredGrid: one VTK_VERTEX cell per particle. Points and
// point data are hard links, so the view costs only the cell arrays.
void write_vtkhdf(const h5::Writer& w, hid_t file, std::size_t n, const std::vector<std::string>& datasets) {
  h5::Id v = w.group(file, "VTKHDF");
  const std::int64_t version[2] = {1, 0};
  w.attr(v.get(), "Version", H5T_NATIVE_INT64, H5T_STD_I64LE, {2}, version);
  w.attr_string(v.get(), "Type", "UnstructuredGrid");
  const std::int64_t count = static_cast<std::int64_t>(n);
  for (const char* name : {"NumberOfPoints", "NumberOfCells", "NumberOfConnectivityIds"})
    w.dataset(v.get(), name, H5T_NATIVE_INT64, H5T_STD_I64LE, {1}, &count);
  w.hard_link(file, "/PartType1/Coordinates", "/VTKHDF/Points");
  std::vector<std::int64_t> ids(n + 1);
  std::iota(ids.begin(), ids.end(), std::int64_t{0});
  w.dataset(v.get(), "Connectivity", H5T_NATIVE_INT64, H5T_STD_I64LE, {n}, ids.data());
  w.dataset(v.get(), "Offsets", H5T_NATIVE_INT64, H5T_STD_I64LE, {n + 1}, ids.data());
  const std::vector<std::uint8_t> types(n, 1);  // VTK_VERTEX
  w.dataset(v.get(), "Types", H5T_NATIVE_UINT8, H5T_STD_U8LE, {n}, types.data());
  h5::Id pd = w.group(v.get(), "PointData");
  for (const std::string& d : datasets) {
    if (d == "Coordinates") continue;
    w.hard_link(file, ("/PartType1/" + d).c_str(), ("/VTKHDF/PointData/" + d).c_str());
  }
}

// All particles' mass when it is one value (the MassTable entry), else a
// negative number (the Masses dataset is written).
double common_mass(const ParticleStore& s) {
  if (!s.has(Attr::Mass)) return s.uniform_mass();
  const double* m = s.scalar(Attr::Mass);
  if (s.size() == 0) return s.uniform_mass();
  return std::all_of(m, m + s.size(), [&](double x) { return x == m[0]; }) ? m[0] : -1.0;
}

}  // namespace

void write_snapshot_hdf5(const System& sys, const std::string& path, const Units& units) {
  h5::quiet();
  const std::string tmp = path + ".tmp";
  const h5::Writer w(path);
  const ParticleStore& s = sys.store();
  const double mass = common_mass(s);
  try {
    h5::Id f = h5::file_id(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT));
    if (!f.valid()) throw OutputError(path + ": write failed (cannot create " + tmp + ")");
    write_header(w, f.get(), sys, s.size(), mass >= 0.0 ? mass : 0.0);
    write_parameters(w, f.get(), sys, units);
    const std::vector<std::string> datasets = write_particles(w, f.get(), s, mass < 0.0);
    write_vtkhdf(w, f.get(), s.size(), datasets);
    if (H5Fflush(f.get(), H5F_SCOPE_GLOBAL) < 0 || !f.close()) w.fail("cannot flush");
  } catch (...) {
    std::remove(tmp.c_str());
    throw;
  }
  detail::commit_temporary(tmp, path);
}

}  // namespace partix
