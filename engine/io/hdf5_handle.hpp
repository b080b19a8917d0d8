#pragma once
// Thin RAII over the HDF5 C API: every id closed exactly once, every failed
// call turned into an exception that names the file and the object. The
// library's own error printing is switched off once per process: partix
// reports errors itself, in one line.
#include <hdf5.h>

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "partix/core/error.hpp"

namespace partix::h5 {

/// Silences HDF5's automatic error stack printing (idempotent).
void quiet();

class Id {
 public:
  using Closer = herr_t (*)(hid_t);
  Id() = default;
  Id(hid_t id, Closer closer) : id_(id), close_(closer) {}
  Id(const Id&) = delete;
  Id& operator=(const Id&) = delete;
  Id(Id&& o) noexcept : id_(std::exchange(o.id_, H5I_INVALID_HID)), close_(o.close_) {}
  Id& operator=(Id&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = std::exchange(o.id_, H5I_INVALID_HID);
      close_ = o.close_;
    }
    return *this;
  }
  ~Id() { reset(); }
  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }
  /// Closes now; false when the close failed (a deferred write error).
  bool close() {
    const bool ok = id_ < 0 || close_(id_) >= 0;
    id_ = H5I_INVALID_HID;
    return ok;
  }

 private:
  void reset() {
    if (id_ >= 0) close_(id_);
    id_ = H5I_INVALID_HID;
  }
  hid_t id_ = H5I_INVALID_HID;
  Closer close_ = nullptr;
};

inline Id file_id(hid_t id) { return {id, H5Fclose}; }
inline Id group_id(hid_t id) { return {id, H5Gclose}; }
inline Id dataset_id(hid_t id) { return {id, H5Dclose}; }
inline Id space_id(hid_t id) { return {id, H5Sclose}; }
inline Id attr_id(hid_t id) { return {id, H5Aclose}; }
inline Id type_id(hid_t id) { return {id, H5Tclose}; }
inline Id plist_id(hid_t id) { return {id, H5Pclose}; }

/// Writer helpers: `where` names the file in messages.
class Writer {
 public:
  explicit Writer(std::string where) : where_(std::move(where)) {}
  Id group(hid_t parent, const char* name) const;
  void attr(hid_t obj, const char* name, hid_t mem_type, hid_t file_type, const std::vector<hsize_t>& dims,
            const void* data) const;
  void attr_f64(hid_t obj, const char* name, double v) const;
  void attr_i32(hid_t obj, const char* name, std::int32_t v) const;
  void attr_string(hid_t obj, const char* name, const std::string& v) const;
  /// A dataset of dims (1 or 2) written from data, contiguous, no filters.
  void dataset(hid_t parent, const char* name, hid_t mem_type, hid_t file_type, const std::vector<hsize_t>& dims,
               const void* data) const;
  void hard_link(hid_t parent, const char* target, const char* name) const;
  [[noreturn]] void fail(const std::string& what) const;

 private:
  std::string where_;
};

}  // namespace partix::h5
