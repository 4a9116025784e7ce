#pragma once
/// The dataset and attribute readers and writers of the snapshot files (io/snapshot_write.cpp,
/// io/snapshot_read.cpp): typed HDF5 datasets of rows × columns, written whole or collectively by
/// rows, and read back with their shapes and sizes checked against the file.
#include <hdf5.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "io/h5.hpp"

namespace sinter::snapshot_hdf5 {

// Version 2: the file's metadata (superblock, object headers) carries HDF5's checksums (file format
// of HDF5 1.10), which HDF5 verifies when it reads them.
constexpr int kFormatVersion = 2;

/// The HDF5 memory type of T (double, int, std::int64_t).
template <class T> hid_t h5type();
template <> inline hid_t h5type<double>() { return H5T_NATIVE_DOUBLE; }
template <> inline hid_t h5type<int>() { return H5T_NATIVE_INT; }
template <> inline hid_t h5type<std::int64_t>() { return H5T_NATIVE_INT64; }

/// The rows [first, first + count) of a dataset that this process writes, and how (a collective
/// write: every process of the file calls, each with its own rows, possibly none).
struct Rows {
  hsize_t first = 0, count = 0;
  hid_t transfer = H5P_DEFAULT;  ///< dataset transfer property list (collective MPI-IO, or default)
  bool all = true;               ///< one process writes every row
};

/// Creates dataset `name` of rows × cols and writes data (all rows, or rows.count rows at rows.first
/// when !rows.all). Returns false if the write failed (a collective write must not stop half-way:
/// the caller decides after the file is closed); throws if the dataset cannot be created.
template <class T>
bool write_dataset(hid_t loc, const char* name, const T* data, hsize_t rows, hsize_t cols, const std::string& path,
                   const Rows& part = Rows()) {
  hsize_t dims[2] = {rows, cols};
  const int rank = cols > 1 ? 2 : 1;
  H5Id space(H5Screate_simple(rank, dims, nullptr), H5Sclose);
  H5Id ds(H5Dcreate2(loc, name, h5type<T>(), space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Dclose);
  SINTER_VERIFY(ds.ok(), IoError, "cannot create dataset " << name << " in " << path);
  if (part.all) {
    if (rows * cols > 0)
      SINTER_VERIFY(H5Dwrite(ds, h5type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data) >= 0, IoError,
                    "cannot write dataset " << name << " in " << path << " (disk full?)");
    return true;
  }
  if (rows * cols == 0) return true;  // nothing is stored (the same on every process)
  hsize_t start[2] = {part.first, 0}, count[2] = {part.count, cols}, mem_dims[2] = {std::max<hsize_t>(part.count, 1), cols};
  H5Id mem(H5Screate_simple(rank, mem_dims, nullptr), H5Sclose);
  if (part.count > 0) {
    H5Sselect_hyperslab(space, H5S_SELECT_SET, start, nullptr, count, nullptr);
  } else {  // this process writes nothing but takes part in the collective write
    H5Sselect_none(space);
    H5Sselect_none(mem);
  }
  const T dummy{};
  return H5Dwrite(ds, h5type<T>(), mem, space, part.transfer, part.count > 0 ? data : &dummy) >= 0;
}

/// Rows (the first dimension) of dataset `name`, checked to have `cols` columns and to fit in the
/// file.
template <class T>
hsize_t dataset_rows(hid_t loc, const char* name, hsize_t cols, const std::string& path) {
  SINTER_VERIFY(H5Lexists(loc, name, H5P_DEFAULT) > 0, InputError,
                path << ": not a complete sinter snapshot (dataset " << name << " missing)");
  H5Id ds(H5Dopen2(loc, name, H5P_DEFAULT), H5Dclose);
  SINTER_VERIFY(ds.ok(), InputError, path << ": cannot open dataset " << name);
  H5Id space(H5Dget_space(ds), H5Sclose);
  hsize_t dims[2] = {0, 1};
  const int nd = H5Sget_simple_extent_dims(space, dims, nullptr);
  SINTER_VERIFY((cols == 1 && nd == 1) || (cols > 1 && nd == 2 && dims[1] == cols), InputError,
                path << ": dataset " << name << " has the wrong shape");
  // Snapshots are written uncompressed, so a dataset cannot hold more bytes than the file: a larger
  // size is a corrupted header (found by fuzzing: it asked for 26 TB).
  std::error_code ec;
  const auto file_bytes = std::filesystem::file_size(path, ec);
  SINTER_VERIFY(!ec && dims[0] <= file_bytes / (sizeof(T) * cols), InputError,
                path << ": dataset " << name << " claims " << dims[0] << " rows, more than the file holds (corrupted?)");
  return dims[0];
}

/// Reads dataset `name` (rows × cols): all rows, or the `count` rows from `first` on.
template <class T>
std::vector<T> read_dataset(hid_t loc, const char* name, hsize_t cols, const std::string& path, hsize_t first = 0,
                            hsize_t count = ~hsize_t(0)) {
  const hsize_t rows = dataset_rows<T>(loc, name, cols, path);
  if (count == ~hsize_t(0)) count = rows - std::min(first, rows);
  SINTER_VERIFY(first + count <= rows, InputError, path << ": dataset " << name << " has " << rows << " rows, not "
                                                        << first + count);
  std::vector<T> v(count * cols);
  if (v.empty()) return v;
  H5Id ds(H5Dopen2(loc, name, H5P_DEFAULT), H5Dclose);
  H5Id space(H5Dget_space(ds), H5Sclose);
  const int rank = cols > 1 ? 2 : 1;
  hsize_t start[2] = {first, 0}, n[2] = {count, cols};
  H5Id mem(H5Screate_simple(rank, n, nullptr), H5Sclose);
  SINTER_VERIFY(H5Sselect_hyperslab(space, H5S_SELECT_SET, start, nullptr, n, nullptr) >= 0 &&
                    H5Dread(ds, h5type<T>(), mem, space, H5P_DEFAULT, v.data()) >= 0,
                InputError, path << ": cannot read dataset " << name << " (file corrupted?)");
  return v;
}

/// The attribute `name` of loc; InputError naming path when it is missing.
inline double read_attr_double(hid_t loc, const char* name, const std::string& path) {
  SINTER_VERIFY(H5Aexists(loc, name) > 0, InputError, path << ": attribute " << name << " missing");
  H5Id a(H5Aopen(loc, name, H5P_DEFAULT), H5Aclose);
  double v = 0;
  H5Aread(a, H5T_NATIVE_DOUBLE, &v);
  return v;
}
/// The integer attribute `name` of loc (stored as 64 bits); InputError naming path when it is missing.
inline long read_attr_long(hid_t loc, const char* name, const std::string& path) {
  SINTER_VERIFY(H5Aexists(loc, name) > 0, InputError, path << ": attribute " << name << " missing");
  H5Id a(H5Aopen(loc, name, H5P_DEFAULT), H5Aclose);
  std::int64_t v = 0;
  H5Aread(a, H5T_NATIVE_INT64, &v);
  return long(v);
}
/// The string attribute `name` of loc; InputError naming path when it is missing or not a string.
inline std::string read_attr_string(hid_t loc, const char* name, const std::string& path) {
  SINTER_VERIFY(H5Aexists(loc, name) > 0, InputError, path << ": attribute " << name << " missing");
  H5Id a(H5Aopen(loc, name, H5P_DEFAULT), H5Aclose);
  H5Id type(H5Aget_type(a), H5Tclose);
  SINTER_VERIFY(H5Tget_class(type) == H5T_STRING, InputError, path << ": attribute " << name << " is not a string");
  std::string s(H5Tget_size(type), '\0');
  H5Id mem(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(mem, s.size());
  H5Aread(a, mem, s.data());
  return std::string(s.c_str());
}

}  // namespace sinter::snapshot_hdf5
