#pragma once
/// The dataset and attribute readers and writers of the snapshot files (io/snapshot_write.cpp,
/// io/snapshot_read.cpp): typed HDF5 datasets of rows × columns, written whole or collectively by
/// rows, and read back with their shapes and sizes checked against the file.
#include <hdf5.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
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

/// Rows per chunk of a checksummed dataset: at most 64 KiB of data, the rows shared evenly over the
/// chunks (HDF5 stores the last chunk whole, however few rows it holds).
inline hsize_t chunk_rows(hsize_t rows, hsize_t cols, std::size_t bytes) {
  const hsize_t target = std::max<hsize_t>(1, hsize_t(1 << 16) / (cols * bytes));
  const hsize_t chunks = (rows + target - 1) / target;
  return std::max<hsize_t>(1, (rows + chunks - 1) / std::max<hsize_t>(chunks, 1));
}

/// Sets the creation properties dcpl of a dataset of rows × cols values of `bytes` each: chunked with
/// HDF5's Fletcher32 checksum per chunk, which HDF5 verifies on every read, so a flipped bit in the
/// data is refused like one in the headers. An empty dataset stores no data and stays contiguous (a
/// chunk cannot be larger than a fixed dimension).
inline void set_checksummed_layout(hid_t dcpl, hsize_t rows, hsize_t cols, std::size_t bytes) {
  if (rows * cols == 0) return;
  hsize_t chunk[2] = {chunk_rows(rows, cols, bytes), cols};
  // Every value is written, so no fill value is (parallel HDF5 allocates the chunks at creation and
  // would otherwise write each one twice).
  SINTER_VERIFY(dcpl >= 0 && H5Pset_chunk(dcpl, cols > 1 ? 2 : 1, chunk) >= 0 && H5Pset_fletcher32(dcpl) >= 0 &&
                    H5Pset_fill_time(dcpl, H5D_FILL_TIME_NEVER) >= 0,
                IoError, "cannot set up the checksummed layout of an HDF5 dataset");
}

/// Creates dataset `name` of rows × cols and writes data (all rows, or rows.count rows at rows.first
/// when !rows.all). Returns false if the write failed (a collective write must not stop half-way:
/// the caller decides after the file is closed); throws if the dataset cannot be created.
template <class T>
bool write_dataset(hid_t loc, const char* name, const T* data, hsize_t rows, hsize_t cols, const std::string& path,
                   const Rows& part = Rows()) {
  hsize_t dims[2] = {rows, cols};
  const int rank = cols > 1 ? 2 : 1;
  H5Id space(H5Screate_simple(rank, dims, nullptr), H5Sclose);
  // Only a file written by one process is checksummed: parallel HDF5 1.10.8 allocates a filtered
  // dataset's chunks when it creates it, and when that fails on one rank alone (a full disk) the
  // others wait for it in H5Dwrite's collective calls for ever (tests/distributed_run.sh).
  H5Id dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  if (part.all) set_checksummed_layout(dcpl, rows, cols, sizeof(T));
  H5Id ds(H5Dcreate2(loc, name, h5type<T>(), space, H5P_DEFAULT, dcpl, H5P_DEFAULT), H5Dclose);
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
  // Snapshots are written uncompressed (a checksum adds 4 bytes per chunk), so a dataset cannot hold
  // more bytes than the file: a larger size is a corrupted header (found by fuzzing: it asked for 26 TB).
  std::error_code ec;
  const auto file_bytes = std::filesystem::file_size(path, ec);
  SINTER_VERIFY(!ec && dims[0] <= file_bytes / (sizeof(T) * cols), InputError,
                path << ": dataset " << name << " claims " << dims[0] << " rows, more than the file holds (corrupted?)");
  return dims[0];
}

/// True if HDF5's error stack (of the call that just failed) holds a Fletcher32 checksum mismatch.
inline bool checksum_failed() {
  bool found = false;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_DOWNWARD,
           [](unsigned, const H5E_error2_t* e, void* found) -> herr_t {
             if (e->desc && std::strstr(e->desc, "Fletcher32")) *static_cast<bool*>(found) = true;
             return 0;
           },
           &found);
  return found;
}

/// Why dataset ds (`name` in its group) could not be read, naming it by its path in the file.
inline std::string unreadable(hid_t ds, const char* name, bool checksum) {
  char full[256] = {0};
  const std::string where = H5Iget_name(ds, full, sizeof full) > 0 ? std::string(full) : std::string(name);
  return checksum ? "dataset " + where + " fails its checksum (corrupted data)"
                  : "cannot read dataset " + where + " (file corrupted?)";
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
  const bool ok = H5Sselect_hyperslab(space, H5S_SELECT_SET, start, nullptr, n, nullptr) >= 0 &&
                  H5Dread(ds, h5type<T>(), mem, space, H5P_DEFAULT, v.data()) >= 0;
  SINTER_VERIFY(ok, InputError, path << ": " << unreadable(ds, name, checksum_failed()));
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
  H5Id space(H5Aget_space(a), H5Sclose);
  SINTER_VERIFY(H5Sget_simple_extent_npoints(space) == 1, InputError,
                path << ": attribute " << name << " is not a single string");
  // The memory type keeps the file's character set (HDF5 converts no ASCII to UTF-8 strings, h5py
  // writes UTF-8); a fixed-length one gets room for a terminating null, so that no character of a
  // NULLPAD or SPACEPAD string (h5py's fixed-length bytes) is dropped.
  H5Id mem(H5Tcopy(H5T_C_S1), H5Tclose);
  SINTER_VERIFY(H5Tset_cset(mem, H5Tget_cset(type)) >= 0, InputError,
                path << ": attribute " << name << " has an unknown character set");
  if (H5Tis_variable_str(type) > 0) {
    SINTER_VERIFY(H5Tset_size(mem, H5T_VARIABLE) >= 0, InputError, path << ": cannot read attribute " << name);
    char* v = nullptr;
    SINTER_VERIFY(H5Aread(a, mem, &v) >= 0, InputError, path << ": cannot read attribute " << name);
    const std::string s = v ? std::string(v) : std::string();
    H5free_memory(v);
    return s;
  }
  std::string s(H5Tget_size(type) + 1, '\0');
  SINTER_VERIFY(H5Tset_size(mem, s.size()) >= 0 && H5Tset_strpad(mem, H5T_STR_NULLTERM) >= 0 &&
                    H5Aread(a, mem, s.data()) >= 0,
                InputError, path << ": cannot read attribute " << name);
  s.resize(std::strlen(s.c_str()));
  if (H5Tget_strpad(type) == H5T_STR_SPACEPAD) s.erase(s.find_last_not_of(' ') + 1);
  return s;
}

}  // namespace sinter::snapshot_hdf5
