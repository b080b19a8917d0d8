// Layout: /Run (attributes: scene path and text, sets, steps, frames
// extent, format version), /Store/<attribute> (rows x n, the element type of
// the attribute) with attributes n and next_id, /State (the scalars as
// attributes, integrator, emitter_carries, neighbors as float64 datasets,
// kernel_<k> as uint8 datasets).
#include "partix/io/checkpoint.hpp"

#include <cstring>
#include <stdexcept>

#include "atomic_file.hpp"
#include "hdf5_handle.hpp"
#include "partix/core/error.hpp"

namespace partix {
namespace {

constexpr std::int32_t kFormat = 3;  // 2: the type attribute; 3: the run's t_end and energy reference
// Read as well: format 2 differs only by the missing t_end (a run by steps).
bool readable_format(std::int32_t f) { return f == 2 || f == kFormat; }

hid_t file_type(AttrType t) {
  return t == AttrType::F64 ? H5T_IEEE_F64LE : t == AttrType::U64 ? H5T_STD_U64LE : H5T_STD_U8LE;
}
hid_t mem_type(AttrType t) {
  return t == AttrType::F64 ? H5T_NATIVE_DOUBLE : t == AttrType::U64 ? H5T_NATIVE_UINT64 : H5T_NATIVE_UINT8;
}

void attr_i64(const h5::Writer& w, hid_t obj, const char* name, std::int64_t v) {
  w.attr(obj, name, H5T_NATIVE_INT64, H5T_STD_I64LE, {}, &v);
}

void write_store(const h5::Writer& w, hid_t file, const ParticleStore& s) {
  h5::Id g = w.group(file, "Store");
  const std::size_t n = s.size(), st = s.stride();
  attr_i64(w, g.get(), "n", static_cast<std::int64_t>(n));
  attr_i64(w, g.get(), "next_id", static_cast<std::int64_t>(s.next_id()));
  // The capacity too: sums over whole blocks (conjugate gradients) see it.
  attr_i64(w, g.get(), "stride", static_cast<std::int64_t>(s.stride()));
  w.attr_i32(g.get(), "spin", s.spin() ? 1 : 0);
  std::vector<std::uint8_t> buf;
  for (Attr a : s.attributes()) {
    const AttrInfo& info = attr_info(a);
    const std::size_t rows = static_cast<std::size_t>(s.rows(a)), width = info.bytes_per_component();
    // Rows of n elements, the store's stride squeezed out.
    buf.resize(rows * n * width);
    const auto* src = reinterpret_cast<const std::uint8_t*>(a == Attr::Id ? static_cast<const void*>(s.ids())
                                                                          : static_cast<const void*>(s.flags(a)));
    for (std::size_t r = 0; r < rows; ++r)
      if (n > 0) std::memcpy(buf.data() + r * n * width, src + r * st * width, n * width);
    w.dataset(g.get(), std::string(info.name).c_str(), mem_type(info.type), file_type(info.type), {rows, n},
              buf.data());
  }
}

void write_state(const h5::Writer& w, hid_t file, const SystemState& s) {
  h5::Id g = w.group(file, "State");
  w.attr_f64(g.get(), "time", s.time);
  w.attr_f64(g.get(), "time_comp", s.time_comp);
  w.attr_f64(g.get(), "last_dt", s.last_dt);
  w.attr_f64(g.get(), "dt", s.dt);
  attr_i64(w, g.get(), "step", s.step);
  attr_i64(w, g.get(), "evaluations", s.evaluations);
  attr_i64(w, g.get(), "jacobian_products", s.jacobian_products);
  attr_i64(w, g.get(), "emitted", static_cast<std::int64_t>(s.emitted));
  attr_i64(w, g.get(), "culled", static_cast<std::int64_t>(s.culled));
  w.attr_i32(g.get(), "a_valid", s.a_valid ? 1 : 0);
  attr_i64(w, g.get(), "kernels", static_cast<std::int64_t>(s.kernels.size()));
  auto doubles = [&](const char* name, const std::vector<double>& v) {
    w.dataset(g.get(), name, H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, {v.size()}, v.data());
  };
  doubles("integrator", s.integrator);
  doubles("emitter_carries", s.emitter_carries);
  doubles("neighbors", s.neighbors);
  for (std::size_t k = 0; k < s.kernels.size(); ++k)
    w.dataset(g.get(), ("kernel_" + std::to_string(k)).c_str(), H5T_NATIVE_UINT8, H5T_STD_U8LE, {s.kernels[k].size()},
              s.kernels[k].data());
}

void write_run(const h5::Writer& w, hid_t file, const System& sys, const CheckpointRun& run) {
  h5::Id g = w.group(file, "Run");
  w.attr_i32(g.get(), "format", kFormat);
  w.attr_string(g.get(), "scene_path", run.scene_path.empty() ? std::string(" ") : run.scene_path);
  // Text as bytes: an attribute holds at most 64 KiB, a scene up to 16 MiB.
  w.dataset(g.get(), "scene_text", H5T_NATIVE_UINT8, H5T_STD_U8LE, {run.scene_text.size()}, run.scene_text.data());
  w.attr_string(g.get(), "integrator", std::string(sys.integrator().name()));
  std::string sets;
  for (const std::string& s : run.sets) sets += s + '\n';
  w.dataset(g.get(), "sets", H5T_NATIVE_UINT8, H5T_STD_U8LE, {sets.size()}, sets.data());
  attr_i64(w, g.get(), "steps", run.steps);
  attr_i64(w, g.get(), "checkpoint_every", run.checkpoint_every);
  w.attr_f64(g.get(), "frames_extent", run.frames_extent);
  w.attr_f64(g.get(), "t_end", run.t_end);
  w.attr_f64(g.get(), "energy0", run.energy0);
  w.attr_f64(g.get(), "energy_scale", run.energy_scale);
}

// Reading.
struct In {
  std::string path;
  [[noreturn]] void fail(const std::string& what) const {
    throw SceneError(path + ": " + what + " (not a partix checkpoint, or truncated)");
  }
  h5::Id group(hid_t f, const char* name) const {
    if (H5Lexists(f, name, H5P_DEFAULT) <= 0) fail(std::string("no /") + name);
    h5::Id g = h5::group_id(H5Gopen2(f, name, H5P_DEFAULT));
    if (!g.valid()) fail(std::string("cannot open /") + name);
    return g;
  }
  template <class T>
  T scalar(hid_t obj, const char* name, hid_t type) const {
    T v{};
    if (H5Aexists(obj, name) <= 0) fail(std::string("no attribute ") + name);
    h5::Id a = h5::attr_id(H5Aopen(obj, name, H5P_DEFAULT));
    if (!a.valid() || H5Aread(a.get(), type, &v) < 0) fail(std::string("cannot read attribute ") + name);
    return v;
  }
  std::string text(hid_t obj, const char* name) const {
    if (H5Aexists(obj, name) <= 0) fail(std::string("no attribute ") + name);
    h5::Id a = h5::attr_id(H5Aopen(obj, name, H5P_DEFAULT));
    h5::Id t = h5::type_id(H5Aget_type(a.get()));
    const std::size_t size = H5Tget_size(t.get());
    std::string s(size, '\0');
    if (H5Aread(a.get(), t.get(), s.data()) < 0) fail(std::string("cannot read attribute ") + name);
    while (!s.empty() && s.back() == '\0') s.pop_back();
    return s == " " ? std::string() : s;
  }
  // A dataset's elements (of the given memory type and element size).
  std::vector<std::uint8_t> data(hid_t g, const std::string& name, hid_t type, std::size_t width,
                                 std::size_t expected) const {
    h5::Id d = h5::dataset_id(H5Dopen2(g, name.c_str(), H5P_DEFAULT));
    if (!d.valid()) fail("no dataset " + name);
    h5::Id space = h5::space_id(H5Dget_space(d.get()));
    const hssize_t count = H5Sget_simple_extent_npoints(space.get());
    if (count < 0 || (expected != SIZE_MAX && static_cast<std::size_t>(count) != expected))
      fail("dataset " + name + " has " + std::to_string(count) + " elements, expected " + std::to_string(expected));
    std::vector<std::uint8_t> out(static_cast<std::size_t>(count) * width);
    if (count > 0 && H5Dread(d.get(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0)
      fail("cannot read dataset " + name);
    return out;
  }
  std::vector<double> doubles(hid_t g, const char* name) const {
    const std::vector<std::uint8_t> b = data(g, name, H5T_NATIVE_DOUBLE, 8, SIZE_MAX);
    std::vector<double> v(b.size() / 8);
    if (!v.empty()) std::memcpy(v.data(), b.data(), b.size());
    return v;
  }
};

h5::Id open(const std::string& path) {
  h5::quiet();
  if (H5Fis_hdf5(path.c_str()) <= 0) throw SceneError(path + ": not an HDF5 file (no checkpoint here, or truncated)");
  h5::Id f = h5::file_id(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT));
  if (!f.valid()) throw SceneError(path + ": cannot open (truncated or corrupt?)");
  return f;
}

}  // namespace

void write_checkpoint(const System& sys, const CheckpointRun& run, const std::string& path) {
  h5::quiet();
  const std::string tmp = path + ".tmp";
  const h5::Writer w(path);
  try {
    h5::Id f = h5::file_id(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT));
    if (!f.valid()) throw OutputError(path + ": write failed (cannot create " + tmp + ")");
    write_run(w, f.get(), sys, run);
    write_store(w, f.get(), sys.store());
    write_state(w, f.get(), sys.save_state());
    if (H5Fflush(f.get(), H5F_SCOPE_GLOBAL) < 0 || !f.close()) w.fail("cannot flush");
  } catch (...) {
    std::remove(tmp.c_str());
    throw;
  }
  detail::commit_temporary(tmp, path);
}

CheckpointRun read_checkpoint_run(const std::string& path) {
  const In in{path};
  h5::Id f = open(path);
  h5::Id g = in.group(f.get(), "Run");
  if (!readable_format(in.scalar<std::int32_t>(g.get(), "format", H5T_NATIVE_INT32)))
    in.fail("written by another version of partix (format " +
            std::to_string(in.scalar<std::int32_t>(g.get(), "format", H5T_NATIVE_INT32)) + ")");
  CheckpointRun run;
  run.scene_path = in.text(g.get(), "scene_path");
  const std::vector<std::uint8_t> text = in.data(g.get(), "scene_text", H5T_NATIVE_UINT8, 1, SIZE_MAX);
  run.scene_text.assign(text.begin(), text.end());
  const std::vector<std::uint8_t> set_bytes = in.data(g.get(), "sets", H5T_NATIVE_UINT8, 1, SIZE_MAX);
  const std::string sets(set_bytes.begin(), set_bytes.end());
  for (std::size_t at = 0; at < sets.size();) {
    const std::size_t nl = sets.find('\n', at);
    run.sets.push_back(sets.substr(at, nl - at));
    at = nl == std::string::npos ? sets.size() : nl + 1;
  }
  run.steps = in.scalar<std::int64_t>(g.get(), "steps", H5T_NATIVE_INT64);
  run.checkpoint_every = in.scalar<std::int64_t>(g.get(), "checkpoint_every", H5T_NATIVE_INT64);
  run.frames_extent = in.scalar<double>(g.get(), "frames_extent", H5T_NATIVE_DOUBLE);
  if (H5Aexists(g.get(), "t_end") > 0) run.t_end = in.scalar<double>(g.get(), "t_end", H5T_NATIVE_DOUBLE);
  if (H5Aexists(g.get(), "energy0") > 0) {
    run.energy0 = in.scalar<double>(g.get(), "energy0", H5T_NATIVE_DOUBLE);
    run.energy_scale = in.scalar<double>(g.get(), "energy_scale", H5T_NATIVE_DOUBLE);
  }
  return run;
}

void read_checkpoint(System& sys, const std::string& path) {
  const In in{path};
  h5::Id f = open(path);
  {
    h5::Id run = in.group(f.get(), "Run");
    if (!readable_format(in.scalar<std::int32_t>(run.get(), "format", H5T_NATIVE_INT32)))
      in.fail("written by another version of partix");
    const std::string integrator = in.text(run.get(), "integrator");
    if (integrator != sys.integrator().name())
      throw SceneError(path + ": a checkpoint of a run with integrator " + integrator + ", this scene uses " +
                       std::string(sys.integrator().name()));
  }
  ParticleStore& s = sys.store();
  {
    h5::Id g = in.group(f.get(), "Store");
    const std::int64_t n_raw = in.scalar<std::int64_t>(g.get(), "n", H5T_NATIVE_INT64);
    const std::int64_t next_raw = in.scalar<std::int64_t>(g.get(), "next_id", H5T_NATIVE_INT64);
    const std::int64_t stride_raw = in.scalar<std::int64_t>(g.get(), "stride", H5T_NATIVE_INT64);
    if (n_raw < 0 || next_raw < n_raw || stride_raw < n_raw || stride_raw > (std::int64_t{1} << 36))
      in.fail("particle counts n = " + std::to_string(n_raw) + ", next_id = " + std::to_string(next_raw) +
              ", stride = " + std::to_string(stride_raw));
    const auto n = static_cast<std::size_t>(n_raw);
    const auto next = static_cast<std::uint64_t>(next_raw);
    if ((in.scalar<std::int32_t>(g.get(), "spin", H5T_NATIVE_INT32) != 0) != s.spin())
      throw SceneError(path + ": the checkpoint's particles " + (s.spin() ? "do not spin" : "spin") +
                       ", this scene's do" + (s.spin() ? "" : " not"));
    for (Attr a : s.attributes())
      if (H5Lexists(g.get(), std::string(attr_info(a).name).c_str(), H5P_DEFAULT) <= 0)
        throw SceneError(path + ": the checkpoint has no attribute " + std::string(attr_info(a).name) +
                         ", which this scene allocates (a checkpoint of another scene?)");
    // Every column read (and its extent checked) before the store changes.
    std::vector<std::vector<std::uint8_t>> columns;
    for (Attr a : s.attributes()) {
      const AttrInfo& info = attr_info(a);
      const std::size_t rows = static_cast<std::size_t>(s.rows(a)), width = info.bytes_per_component();
      columns.push_back(in.data(g.get(), std::string(info.name), mem_type(info.type), width, rows * n));
    }
    // Empty the store, then take the checkpoint's particles as they were,
    // with the capacity they had.
    std::vector<std::uint8_t> keep(s.size(), 0);
    s.compact(keep);
    s.rewind_ids(0);
    s.reserve(static_cast<std::size_t>(stride_raw));
    s.add(n);
    const std::size_t st = s.stride();
    if (st != static_cast<std::size_t>(stride_raw))
      throw SceneError(path + ": the store's capacity " + std::to_string(st) + " is not the checkpoint's " +
                       std::to_string(stride_raw));
    std::size_t column = 0;
    for (Attr a : s.attributes()) {
      const AttrInfo& info = attr_info(a);
      const std::size_t rows = static_cast<std::size_t>(s.rows(a)), width = info.bytes_per_component();
      const std::vector<std::uint8_t>& b = columns[column++];
      auto* dst = reinterpret_cast<std::uint8_t*>(a == Attr::Id ? static_cast<void*>(s.mutable_ids())
                                                                : static_cast<void*>(s.flags(a)));
      for (std::size_t r = 0; r < rows; ++r)
        if (n > 0) std::memcpy(dst + r * st * width, b.data() + r * n * width, n * width);
    }
    try {
      s.restore_ids(next);
    } catch (const std::invalid_argument&) {
      in.fail("ids at or above next_id");
    }
  }
  h5::Id g = in.group(f.get(), "State");
  SystemState st;
  st.time = in.scalar<double>(g.get(), "time", H5T_NATIVE_DOUBLE);
  st.time_comp = in.scalar<double>(g.get(), "time_comp", H5T_NATIVE_DOUBLE);
  st.last_dt = in.scalar<double>(g.get(), "last_dt", H5T_NATIVE_DOUBLE);
  st.dt = in.scalar<double>(g.get(), "dt", H5T_NATIVE_DOUBLE);
  st.step = in.scalar<std::int64_t>(g.get(), "step", H5T_NATIVE_INT64);
  st.evaluations = in.scalar<std::int64_t>(g.get(), "evaluations", H5T_NATIVE_INT64);
  st.jacobian_products = in.scalar<std::int64_t>(g.get(), "jacobian_products", H5T_NATIVE_INT64);
  st.emitted = static_cast<std::uint64_t>(in.scalar<std::int64_t>(g.get(), "emitted", H5T_NATIVE_INT64));
  st.culled = static_cast<std::uint64_t>(in.scalar<std::int64_t>(g.get(), "culled", H5T_NATIVE_INT64));
  st.a_valid = in.scalar<std::int32_t>(g.get(), "a_valid", H5T_NATIVE_INT32) != 0;
  st.integrator = in.doubles(g.get(), "integrator");
  st.emitter_carries = in.doubles(g.get(), "emitter_carries");
  st.neighbors = in.doubles(g.get(), "neighbors");
  const auto kernels = in.scalar<std::int64_t>(g.get(), "kernels", H5T_NATIVE_INT64);
  for (std::int64_t k = 0; k < kernels; ++k)
    st.kernels.push_back(in.data(g.get(), "kernel_" + std::to_string(k), H5T_NATIVE_UINT8, 1, SIZE_MAX));
  try {
    sys.restore_state(st);
  } catch (const std::invalid_argument& e) {
    throw SceneError(path + ": " + e.what());
  }
}

}  // namespace partix
