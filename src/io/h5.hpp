#pragma once
/// Small RAII and attribute helpers over the HDF5 C API, shared by the HDF5 writers.
#include <hdf5.h>

#include <cstdint>
#include <string>

#include "core/error.hpp"

namespace sinter {

/// Owns one HDF5 identifier and closes it with the matching function.
class H5Id {
 public:
  H5Id(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  ~H5Id() {
    if (id_ >= 0) close_(id_);
  }
  H5Id(const H5Id&) = delete;
  H5Id& operator=(const H5Id&) = delete;
  operator hid_t() const { return id_; }
  bool ok() const { return id_ >= 0; }
  /// Gives the identifier up without closing it (a parallel file after a failed write: HDF5 1.10.8
  /// closing it deadlocks, its ranks waiting in different collective calls).
  void abandon() { id_ = -1; }
  /// Closes now; returns the close function's status (negative: failed, e.g. the last write of a file).
  herr_t close() {
    const herr_t r = id_ >= 0 ? close_(id_) : 0;
    id_ = -1;
    return r;
  }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

inline void attr_double(hid_t loc, const char* name, double v) {
  H5Id space(H5Screate(H5S_SCALAR), H5Sclose);
  H5Id a(H5Acreate2(loc, name, H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  SINTER_VERIFY(a.ok() && H5Awrite(a, H5T_NATIVE_DOUBLE, &v) >= 0, IoError, "cannot write HDF5 attribute " << name);
}
inline void attr_long(hid_t loc, const char* name, long v) {
  std::int64_t w = v;
  H5Id space(H5Screate(H5S_SCALAR), H5Sclose);
  H5Id a(H5Acreate2(loc, name, H5T_NATIVE_INT64, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  SINTER_VERIFY(a.ok() && H5Awrite(a, H5T_NATIVE_INT64, &w) >= 0, IoError, "cannot write HDF5 attribute " << name);
}
inline void attr_string(hid_t loc, const char* name, const std::string& v) {
  H5Id type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type, v.size() + 1);
  H5Id space(H5Screate(H5S_SCALAR), H5Sclose);
  H5Id a(H5Acreate2(loc, name, type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  SINTER_VERIFY(a.ok() && H5Awrite(a, type, v.c_str()) >= 0, IoError, "cannot write HDF5 attribute " << name);
}

}  // namespace sinter
