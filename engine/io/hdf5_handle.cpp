#include "hdf5_handle.hpp"

#include <mutex>

namespace partix::h5 {

void quiet() {
  static std::once_flag once;
  std::call_once(once, [] { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); });
}

void Writer::fail(const std::string& what) const {
  throw OutputError(where_ + ": write failed (" + what + "; disk full?)");
}

Id Writer::group(hid_t parent, const char* name) const {
  Id g = group_id(H5Gcreate2(parent, name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
  if (!g.valid()) fail(std::string("cannot create group ") + name);
  return g;
}

void Writer::attr(hid_t obj, const char* name, hid_t mem_type, hid_t file_type, const std::vector<hsize_t>& dims,
                  const void* data) const {
  Id space = space_id(dims.empty() ? H5Screate(H5S_SCALAR)
                                   : H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr));
  Id a = attr_id(H5Acreate2(obj, name, file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT));
  if (!a.valid() || H5Awrite(a.get(), mem_type, data) < 0) fail(std::string("cannot write attribute ") + name);
}

void Writer::attr_f64(hid_t obj, const char* name, double v) const {
  attr(obj, name, H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, {}, &v);
}

void Writer::attr_i32(hid_t obj, const char* name, std::int32_t v) const {
  attr(obj, name, H5T_NATIVE_INT32, H5T_STD_I32LE, {}, &v);
}

// A fixed-length ASCII string: what VTK's HDF reader expects of `Type`.
void Writer::attr_string(hid_t obj, const char* name, const std::string& v) const {
  Id t = type_id(H5Tcopy(H5T_C_S1));
  if (!t.valid() || H5Tset_size(t.get(), v.size()) < 0 || H5Tset_strpad(t.get(), H5T_STR_NULLPAD) < 0)
    fail("cannot make a string type");
  attr(obj, name, t.get(), t.get(), {}, v.data());
}

void Writer::dataset(hid_t parent, const char* name, hid_t mem_type, hid_t file_type, const std::vector<hsize_t>& dims,
                     const void* data) const {
  Id space = space_id(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr));
  Id d = dataset_id(H5Dcreate2(parent, name, file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
  if (!d.valid()) fail(std::string("cannot create dataset ") + name);
  // An empty dataset has nothing to write (and a null buffer).
  hsize_t count = 1;
  for (hsize_t n : dims) count *= n;
  if (count > 0 && H5Dwrite(d.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
    fail(std::string("cannot write dataset ") + name);
  if (!d.close()) fail(std::string("cannot close dataset ") + name);
}

void Writer::hard_link(hid_t parent, const char* target, const char* name) const {
  if (H5Lcreate_hard(parent, target, parent, name, H5P_DEFAULT, H5P_DEFAULT) < 0)
    fail(std::string("cannot link ") + name + " to " + target);
}

}  // namespace partix::h5
