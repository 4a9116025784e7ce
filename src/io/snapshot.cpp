#include "io/snapshot.hpp"

#include "parallel/partition.hpp"

#include <hdf5.h>

#include <fcntl.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <array>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <unordered_map>

#include "core/error.hpp"
#include "io/h5.hpp"

namespace fs = std::filesystem;

namespace sinter {

namespace {

// Version 2: the file's metadata (superblock, object headers) carries HDF5's checksums (file format
// of HDF5 1.10), which HDF5 verifies when it reads them.
constexpr int kFormatVersion = 2;

template <class T> hid_t h5type();
template <> hid_t h5type<double>() { return H5T_NATIVE_DOUBLE; }
template <> hid_t h5type<int>() { return H5T_NATIVE_INT; }
template <> hid_t h5type<std::int64_t>() { return H5T_NATIVE_INT64; }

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

double read_attr_double(hid_t loc, const char* name, const std::string& path) {
  SINTER_VERIFY(H5Aexists(loc, name) > 0, InputError, path << ": attribute " << name << " missing");
  H5Id a(H5Aopen(loc, name, H5P_DEFAULT), H5Aclose);
  double v = 0;
  H5Aread(a, H5T_NATIVE_DOUBLE, &v);
  return v;
}
long read_attr_long(hid_t loc, const char* name, const std::string& path) {
  SINTER_VERIFY(H5Aexists(loc, name) > 0, InputError, path << ": attribute " << name << " missing");
  H5Id a(H5Aopen(loc, name, H5P_DEFAULT), H5Aclose);
  std::int64_t v = 0;
  H5Aread(a, H5T_NATIVE_INT64, &v);
  return long(v);
}
std::string read_attr_string(hid_t loc, const char* name, const std::string& path) {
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

}  // namespace

bool is_snapshot_name(const std::string& n) {
  return n.size() > 4 && std::isdigit(static_cast<unsigned char>(n[0])) && n.compare(n.size() - 3, 3, ".h5") == 0 &&
         n.find('.') == n.size() - 3;
}

namespace {
/// Forces a written file (or a folder's entries) to the disk; throws IoError if that fails.
void sync_to_disk(const std::string& path, bool directory) {
  const int fd = ::open(path.c_str(), directory ? (O_RDONLY | O_DIRECTORY) : O_RDONLY);
  SINTER_VERIFY(fd >= 0, IoError, "cannot open " << path << " to sync it: " << std::strerror(errno));
  const int r = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  SINTER_VERIFY(r == 0 || directory, IoError, "cannot sync " << path << " to the disk (disk full?): " << std::strerror(err));
}

/// Writes `path` through `tmp`: write(tmp), sync it, rename it over path, sync the folder. On any
/// failure tmp is removed and path is left as it was (the earlier output survives).
template <class Write>
void replace_atomically(const std::string& path, const std::string& tmp, Write&& write) {
  try {
    write();
    sync_to_disk(tmp, false);
    std::error_code ec;
    fs::rename(tmp, path, ec);
    SINTER_VERIFY(!ec, IoError, "cannot rename " << tmp << " to " << path << ": " << ec.message());
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
  const fs::path dir = fs::path(path).parent_path();
  sync_to_disk(dir.empty() ? std::string(".") : dir.string(), true);  // the rename itself (best effort)
}

/// Keeps the core driver's memory image of a file when HDF5 closes it (H5Fget_file_image of HDF5
/// 1.10.8 returns an image whose superblock checksum is wrong for the 1.10 format: HDF5 issue
/// #1915, fixed in 2025; the image at close is the real closed file).
struct ClosedImage {
  void* mem = nullptr;      ///< the closed file's bytes (owned once HDF5 has closed the file)
  std::size_t allocated = 0;  ///< mem's size (0 if HDF5 allocated it itself: then it is not trusted)
  std::map<void*, std::size_t> sizes;  ///< the buffers allocated through these callbacks
  ClosedImage() = default;
  ClosedImage(const ClosedImage&) = delete;
  ClosedImage& operator=(const ClosedImage&) = delete;
  ~ClosedImage() { std::free(mem); }
  static void* malloc_cb(std::size_t size, H5FD_file_image_op_t, void* u) {
    void* p = std::malloc(size);
    if (p) static_cast<ClosedImage*>(u)->sizes[p] = size;
    return p;
  }
  static void* memcpy_cb(void* dest, const void* src, std::size_t size, H5FD_file_image_op_t, void*) {
    return std::memcpy(dest, src, size);
  }
  static void* realloc_cb(void* ptr, std::size_t size, H5FD_file_image_op_t, void* u) {
    auto* self = static_cast<ClosedImage*>(u);
    const auto it = self->sizes.find(ptr);  // before the realloc: ptr is not to be used after it
    const std::size_t old = it == self->sizes.end() ? 0 : it->second;
    if (it != self->sizes.end()) self->sizes.erase(it);
    void* p = std::realloc(ptr, size);
    if (p) self->sizes[p] = size;
    else if (old > 0) self->sizes[ptr] = old;  // failed: ptr is still the buffer
    return p;
  }
  static herr_t free_cb(void* ptr, H5FD_file_image_op_t op, void* u) {
    auto* self = static_cast<ClosedImage*>(u);
    const auto it = self->sizes.find(ptr);
    const std::size_t size = it == self->sizes.end() ? 0 : it->second;
    if (it != self->sizes.end()) self->sizes.erase(it);
    if (op == H5FD_FILE_IMAGE_OP_FILE_CLOSE && ptr && !self->mem) {  // keep it
      self->mem = ptr;
      self->allocated = size;
    } else {
      std::free(ptr);
    }
    return 0;
  }
  static void* copy_cb(void* u) { return u; }
  static herr_t udata_free_cb(void*) { return 0; }
  H5FD_file_image_callbacks_t callbacks() {
    return {malloc_cb, memcpy_cb, realloc_cb, free_cb, copy_cb, udata_free_cb, this};
  }
};
}  // namespace

void require_free_space(const std::string& dir, double bytes, const std::string& what) {
  struct statvfs st {};
  if (::statvfs(dir.empty() ? "." : dir.c_str(), &st) != 0) return;
  const double free_bytes = double(st.f_bavail) * double(st.f_frsize);
  SINTER_VERIFY(free_bytes >= bytes, IoError,
                what << " needs " << bytes / 1e9 << " GB in " << (dir.empty() ? "." : dir) << ", only "
                     << free_bytes / 1e9 << " GB free (disk full?)");
}

void write_text_atomic(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  replace_atomically(path, tmp, [&] {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    SINTER_VERIFY(out.good(), IoError, "cannot write " << tmp);
    out << text;
    out.flush();
    SINTER_VERIFY(out.good(), IoError, "write failed (disk full?): " << tmp);
  });
}

namespace {
/// Writes the snapshot's attributes and datasets into the open file f. On a group of several
/// processes the file is open on all of them (MPI-IO): each writes the particles it owns and its
/// share of the contacts, rank 0 the materials; every process holds the whole state. Returns false
/// if a dataset write failed on this process.
bool fill_snapshot(hid_t f, const Sample& s, const ContactNetwork& net, const MaterialTable& mats,
                   const SnapshotMeta& meta, const std::string& tmp, const ProcessGroup& group) {
  H5Id transfer(H5Pcreate(H5P_DATASET_XFER), H5Pclose);
  if (!group.serial()) H5Pset_dxpl_mpio(transfer, H5FD_MPIO_COLLECTIVE);
  // A share (Sample::share) writes its own particles at their global rows and the contacts it
  // counts (counts_here: each contact on one rank), after those of the lower ranks.
  const bool share = s.share.active;
  std::vector<std::size_t> mine;  // a share: the contacts written here, in the network's order
  if (share)
    for (std::size_t c = 0; c < net.size(); ++c)
      if (counts_here(s, net, c)) mine.push_back(c);
  const std::size_t n = share ? std::size_t(s.share.n_global) : s.p.size();
  const std::size_t m = share ? std::size_t(group.sum(long(mine.size()))) : net.size();
  const NodeRange own = share ? NodeRange{s.share.owned_begin, s.share.owned_begin + s.share.n_owned}
                              : group.owned_particles(int(n));
  const std::size_t c0 = share ? std::size_t(group.exclusive_sum(long(mine.size())))
                               : m * std::size_t(group.rank()) / std::size_t(group.size()),
                    c1 = share ? c0 + mine.size() : m * std::size_t(group.rank() + 1) / std::size_t(group.size());
  const std::size_t b = share ? 0 : std::size_t(own.begin);  // first own particle in s.p
  auto contact = [&](std::size_t q) { return share ? mine[q] : c0 + q; };  // the q-th contact written here
  auto rows = [&](std::size_t first, std::size_t end) {
    Rows r;
    r.all = group.serial();
    r.first = first;
    r.count = end - first;
    r.transfer = transfer;
    return r;
  };
  const Rows prow = rows(std::size_t(own.begin), std::size_t(own.end)), crow = rows(c0, c1);
  bool ok = true;
  attr_string(f, "format", "sinter-snapshot");
  attr_long(f, "version", kFormatVersion);
  attr_string(f, "stage", meta.stage);
  attr_string(f, "label", meta.label);
  attr_string(f, "case_hash", meta.case_hash);
  attr_long(f, "stops_done", meta.stops_done);
  attr_long(f, "step", s.step);
  attr_double(f, "time", s.time);
  attr_double(f, "tau", meta.tau);
  attr_double(f, "normalized_time", meta.tau > 0 ? s.time / meta.tau : 0.0);
  attr_double(f, "dt_next", meta.dt_next);
  attr_double(f, "porosity", meta.porosity);
  attr_double(f, "eps_rate", meta.eps_rate);
  attr_double(f, "kept_mean_radius", meta.kept_mean_radius);
  attr_double(f, "lx", s.box.lx);
  attr_double(f, "ly", s.box.ly);
  attr_double(f, "top_z", s.box.top_z);
  attr_long(f, "periodic_xy", s.box.periodic_xy ? 1 : 0);
  attr_string(f, "top", s.box.top == TopMode::Plate ? "plate" : "free");
  attr_long(f, "bottom_free", s.box.bottom_free ? 1 : 0);

  const std::size_t nl = std::size_t(own.size());
  H5Id gp(H5Gcreate2(f, "particles", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
  ok &= write_dataset(gp, "id", s.p.id.data() + b, n, 1, tmp, prow);
  std::vector<double> pos(3 * nl);
  for (std::size_t a = 0; a < nl; ++a)
    for (int d = 0; d < 3; ++d) pos[3 * a + d] = s.p.x[b + a][d];
  ok &= write_dataset(gp, "position", pos.data(), n, 3, tmp, prow);
  ok &= write_dataset(gp, "radius", s.p.radius.data() + b, n, 1, tmp, prow);
  ok &= write_dataset(gp, "material", s.p.material.data() + b, n, 1, tmp, prow);
  ok &= write_dataset(gp, "species", s.p.species.data() + b, n, 1, tmp, prow);
  ok &= write_dataset(gp, "layer", s.p.layer.data() + b, n, 1, tmp, prow);

  const std::size_t ml = c1 - c0;
  H5Id gc(H5Gcreate2(f, "contacts", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
  std::vector<std::int64_t> pair(2 * ml);
  std::vector<int> kind(ml);
  std::vector<double> a(ml), a2(ml), h(ml);
  for (std::size_t q = 0; q < ml; ++q) {
    const std::size_t c = contact(q);
    a2[q] = net.a2[c];
    h[q] = net.h[c];
    pair[2 * q] = s.p.id[std::size_t(net.i[c])];
    pair[2 * q + 1] = net.kind[c] == ContactKind::Pair ? s.p.id[std::size_t(net.j[c])]
                      : net.kind[c] == ContactKind::Bottom ? -1 : -2;
    kind[q] = int(net.kind[c]);
    a[q] = std::sqrt(net.a2[c]);
  }
  ok &= write_dataset(gc, "pair", pair.data(), m, 2, tmp, crow);
  ok &= write_dataset(gc, "kind", kind.data(), m, 1, tmp, crow);
  ok &= write_dataset(gc, "bond_radius", a.data(), m, 1, tmp, crow);
  ok &= write_dataset(gc, "bond_radius_squared", a2.data(), m, 1, tmp, crow);
  ok &= write_dataset(gc, "indentation", h.data(), m, 1, tmp, crow);

  H5Id gm(H5Gcreate2(f, "materials", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
  std::string names, phases;
  for (const auto& mt : mats.items) {
    names += (names.empty() ? "" : ",") + mt.name;
    phases += (phases.empty() ? "" : ",") + std::string(phase_name(mt.phase));
  }
  attr_string(gm, "names", names);
  attr_string(gm, "phases", phases);
  std::vector<double> dens;
  for (const auto& mt : mats.items) dens.push_back(mt.density);
  ok &= write_dataset(gm, "density", dens.data(), dens.size(), 1, tmp, rows(0, group.writer() ? dens.size() : 0));
  return ok;
}
}  // namespace

namespace {
/// write_snapshot on several processes: one file written collectively through MPI-IO (HDF5's mpio
/// driver) into path.tmp, then renamed by rank 0. HDF5 writes it directly, not through a memory
/// image, so a free-space check of its size comes first. Any failure on any process makes every
/// process throw, with path left as it was.
void write_snapshot_collective(const std::string& path, const Sample& s, const ContactNetwork& net,
                               const MaterialTable& mats, const SnapshotMeta& meta, const ProcessGroup& group) {
  const std::string tmp = path + ".tmp";
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  // The datasets' bytes (particles: id, position, radius, material, species, layer; contacts: pair,
  // kind, three doubles), plus room for the metadata.
  const double particles = s.share.active ? double(s.share.n_global) : double(s.p.size());
  const double contacts = s.share.active ? double(whole_contacts(s, net, group)) : double(net.size());
  const double bytes = particles * 52.0 + contacts * 44.0 + 1e6;
  std::string why;
  if (group.writer()) try {
      require_free_space(fs::path(path).parent_path().string(), 1.05 * bytes, "the snapshot " + path);
    } catch (const IoError& e) {
      why = e.what();
    }
  auto fail_all = [&](bool ok_here, const std::string& what) {  // collective: throws on every process
    if (group.all_true(ok_here)) return;
    if (group.writer()) {
      std::error_code ec;
      fs::remove(tmp, ec);
    }
    group.barrier();
    throw IoError(ok_here ? "writing " + path + " failed on another process" : what);
  };
  fail_all(why.empty(), why);
  bool ok = true;
  std::string what = "cannot write " + tmp + " (disk full?)";
  {
    H5Id fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
    ok = fapl.ok() && H5Pset_libver_bounds(fapl, H5F_LIBVER_V110, H5F_LIBVER_V110) >= 0 &&
         H5Pset_fapl_mpio(fapl, group.comm(), MPI_INFO_NULL) >= 0;
    fail_all(ok, "cannot set up parallel HDF5 for " + tmp);
    H5Id f(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl), H5Fclose);
    fail_all(f.ok(), "cannot create " + tmp);
    ok = group.all_true(fill_snapshot(f, s, net, mats, meta, tmp, group));
    // After a failed write HDF5 1.10.8 deadlocks in H5Fclose (its ranks wait in different collective
    // calls; seen with a file-size limit): the file is given up, not closed, and the error ends the
    // run (MPI_Abort, so HDF5 never tries again at exit). A failure of the close itself, the last
    // metadata written after every dataset went through, can still hang there; the free-space check
    // above is what keeps a full disk from getting that far.
    if (!ok) f.abandon();
    else ok = f.close() >= 0;
  }
  fail_all(ok, what);
  if (group.writer()) try {
      sync_to_disk(tmp, false);
      std::error_code ec;
      fs::rename(tmp, path, ec);
      SINTER_VERIFY(!ec, IoError, "cannot rename " << tmp << " to " << path << ": " << ec.message());
      const fs::path dir = fs::path(path).parent_path();
      sync_to_disk(dir.empty() ? std::string(".") : dir.string(), true);
    } catch (const IoError& e) {
      ok = false;
      what = e.what();
    }
  fail_all(ok, what);
}
}  // namespace

void write_snapshot(const std::string& path, const Sample& s, const ContactNetwork& net,
                    const MaterialTable& mats, const SnapshotMeta& meta, const ProcessGroup& group) {
  if (!group.serial()) return write_snapshot_collective(path, s, net, mats, meta, group);
  SINTER_VERIFY(!s.share.active, std::logic_error, "write_snapshot: a share of a sample needs its group to write it");
  const std::string tmp = path + ".tmp";
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  // A temporary file left by a run killed while writing would be read in by the core driver (HDF5
  // 1.10.8 loads an existing file into its image even without a backing store, in a buffer of that
  // file's size: the image was then shorter than the new file; found by a kill-and-resume trial).
  {
    std::error_code ec;
    fs::remove(tmp, ec);
  }
  // The file is built in memory (HDF5's core driver, no backing store) and then written by plain
  // writes: a disk that fills up fails those writes, which are checked, instead of failing inside
  // HDF5 (HDF5 1.10.8 then keeps a half-closed file that crashes it at exit).
  ClosedImage closed;
  {
    // The HDF5 1.10 file format: checksummed metadata, so a corrupted header is refused by HDF5
    // instead of being parsed (readable by HDF5 1.10 and later: h5py, ParaView).
    H5Id fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
    H5FD_file_image_callbacks_t cb = closed.callbacks();
    SINTER_VERIFY(fapl.ok() && H5Pset_libver_bounds(fapl, H5F_LIBVER_V110, H5F_LIBVER_V110) >= 0 &&
                      H5Pset_fapl_core(fapl, 1 << 20, 0) >= 0 && H5Pset_file_image_callbacks(fapl, &cb) >= 0,
                  IoError, "cannot set the HDF5 file format for " << tmp);
    H5Id f(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl), H5Fclose);
    SINTER_VERIFY(f.ok(), IoError, "cannot create " << tmp << " in memory");
    fill_snapshot(f, s, net, mats, meta, tmp, ProcessGroup());
    SINTER_VERIFY(H5Fflush(f, H5F_SCOPE_GLOBAL) >= 0, IoError, "cannot flush " << tmp);
    SINTER_VERIFY(f.close() >= 0, IoError, "cannot close " << tmp << " in memory");
  }
  SINTER_VERIFY(closed.mem && closed.allocated >= 48, IoError, "HDF5 kept no image of " << tmp);
  const char* image = static_cast<const char*>(closed.mem);
  // The core driver's buffer grows in whole increments; the file ends at the superblock's
  // end-of-file address (superblock version 2 or 3 with 8-byte addresses: bytes 28–35).
  std::uint64_t eof = 0;
  const bool v23 = std::memcmp(image, "\x89HDF\r\n\x1a\n", 8) == 0 && (image[8] == 2 || image[8] == 3) && image[9] == 8;
  if (v23)
    for (int k = 7; k >= 0; --k) eof = (eof << 8) | static_cast<unsigned char>(image[28 + k]);
  SINTER_VERIFY(v23 && eof >= 48 && eof <= closed.allocated, IoError,
                "unexpected HDF5 image of " << tmp << " (superblock version " << int(image[8]) << ", end " << eof
                                            << " of " << closed.allocated << " bytes)");
  const std::size_t bytes = std::size_t(eof);
  require_free_space(fs::path(path).parent_path().string(), double(bytes), "the snapshot " + path);
  replace_atomically(path, tmp, [&] {
    std::FILE* out = std::fopen(tmp.c_str(), "wb");
    SINTER_VERIFY(out, IoError, "cannot create " << tmp << ": " << std::strerror(errno));
    const std::size_t written = std::fwrite(image, 1, bytes, out);
    const int err = errno;
    const bool ok = std::fclose(out) == 0;
    SINTER_VERIFY(written == bytes && ok, IoError,
                  "cannot write " << tmp << " (disk full?): " << std::strerror(written == bytes ? errno : err));
  });
}

namespace {
/// Opens a snapshot read-only and checks that it is one of this program's format; the caller closes
/// the identifier.
hid_t open_snapshot(const std::string& path) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  SINTER_VERIFY(fs::exists(path), InputError, "snapshot not found: " << path);
  SINTER_VERIFY(H5Fis_hdf5(path.c_str()) > 0, InputError, path << ": not an HDF5 file (truncated or corrupted?)");
  H5Id f(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  SINTER_VERIFY(f.ok(), InputError, path << ": cannot open as HDF5");
  // Before any object header is read: snapshots have checksummed metadata (superblock version >= 2).
  // An older file format has none, and HDF5 1.10.8 itself overflows a buffer on some corrupted
  // headers of that format (found by fuzzing, tests/fuzz_regressions/).
  H5F_info2_t info;
  SINTER_VERIFY(H5Fget_info2(f, &info) >= 0 && info.super.version >= 2, InputError,
                path << ": not a sinter snapshot of format version " << kFormatVersion
                     << " (HDF5 superblock version " << info.super.version
                     << ", without metadata checksums; older snapshots must be rewritten by re-running)");
  SINTER_VERIFY(H5Aexists(f, "format") > 0 && read_attr_string(f, "format", path) == "sinter-snapshot",
                InputError, path << ": not a sinter snapshot");
  const long version = read_attr_long(f, "version", path);
  SINTER_VERIFY(version == kFormatVersion, InputError,
                path << ": snapshot format version " << version << ", this program reads version " << kFormatVersion);
  const hid_t id = f;
  f.abandon();
  return id;
}

/// The root attributes: meta, and s reset to the stored clock and box (no particles).
void read_attributes(hid_t f, const std::string& path, Sample& s, SnapshotMeta& meta) {
  meta.stage = read_attr_string(f, "stage", path);
  meta.label = read_attr_string(f, "label", path);
  meta.case_hash = read_attr_string(f, "case_hash", path);
  meta.stops_done = int(read_attr_long(f, "stops_done", path));
  meta.dt_next = read_attr_double(f, "dt_next", path);
  meta.porosity = read_attr_double(f, "porosity", path);
  meta.tau = read_attr_double(f, "tau", path);
  meta.eps_rate = read_attr_double(f, "eps_rate", path);
  meta.kept_mean_radius = H5Aexists(f, "kept_mean_radius") > 0 ? read_attr_double(f, "kept_mean_radius", path) : 0.0;  // optional
  s = Sample();
  s.step = read_attr_long(f, "step", path);
  s.time = read_attr_double(f, "time", path);
  s.box.lx = read_attr_double(f, "lx", path);
  s.box.ly = read_attr_double(f, "ly", path);
  s.box.top_z = read_attr_double(f, "top_z", path);
  s.box.periodic_xy = read_attr_long(f, "periodic_xy", path) != 0;
  s.box.top = read_attr_string(f, "top", path) == "free" ? TopMode::Free : TopMode::Plate;
  s.box.bottom_free = H5Aexists(f, "bottom_free") > 0 && read_attr_long(f, "bottom_free", path) != 0;  // optional
}

/// The material table (names, phases, densities).
void read_materials(hid_t f, const std::string& path, MaterialTable& mats) {
  H5Id gm(H5Gopen2(f, "materials", H5P_DEFAULT), H5Gclose);
  SINTER_VERIFY(gm.ok(), InputError, path << ": group /materials missing");
  mats.items.clear();
  std::stringstream names(read_attr_string(gm, "names", path)), phases(read_attr_string(gm, "phases", path));
  const auto dens = read_dataset<double>(gm, "density", 1, path);
  for (std::string nm, ph; std::getline(names, nm, ',') && std::getline(phases, ph, ',');) {
    Material mt;
    mt.name = nm;
    mt.phase = ph == "electronic" ? Phase::Electronic : ph == "ionic" ? Phase::Ionic
               : ph == "fugitive" ? Phase::Fugitive : Phase::Inert;
    mt.density = mats.items.size() < dens.size() ? dens[mats.items.size()] : 6000.0;
    mats.items.push_back(mt);
  }
}

/// Reads the particle rows [first, first + count) into p and checks them (finite positions, positive
/// radii, known materials, ids >= 0).
void read_particles(hid_t f, const std::string& path, hsize_t first, hsize_t count, std::size_t n_materials,
                    Particles& p) {
  H5Id gp(H5Gopen2(f, "particles", H5P_DEFAULT), H5Gclose);
  SINTER_VERIFY(gp.ok(), InputError, path << ": group /particles missing");
  const hsize_t n = dataset_rows<std::int64_t>(gp, "id", 1, path);
  for (const char* name : {"radius", "material", "species", "layer"})
    SINTER_VERIFY(dataset_rows<double>(gp, name, 1, path) == n, InputError,
                  path << ": particle datasets have inconsistent lengths");
  SINTER_VERIFY(dataset_rows<double>(gp, "position", 3, path) == n, InputError,
                path << ": particle datasets have inconsistent lengths");
  if (count == ~hsize_t(0)) count = n;
  p.id = read_dataset<std::int64_t>(gp, "id", 1, path, first, count);
  const auto pos = read_dataset<double>(gp, "position", 3, path, first, count);
  p.radius = read_dataset<double>(gp, "radius", 1, path, first, count);
  p.material = read_dataset<int>(gp, "material", 1, path, first, count);
  p.species = read_dataset<int>(gp, "species", 1, path, first, count);
  p.layer = read_dataset<int>(gp, "layer", 1, path, first, count);
  p.x.resize(std::size_t(count));
  for (std::size_t a = 0; a < std::size_t(count); ++a) {
    p.x[a] = Vec3(pos[3 * a], pos[3 * a + 1], pos[3 * a + 2]);
    SINTER_VERIFY(std::isfinite(pos[3 * a]) && std::isfinite(pos[3 * a + 1]) && std::isfinite(pos[3 * a + 2]) &&
                      p.radius[a] > 0,
                  InputError, path << ": particle " << p.id[a] << " has a non-finite position or radius <= 0");
    SINTER_VERIFY(p.material[a] >= 0 && std::size_t(p.material[a]) < n_materials, InputError,
                  path << ": particle " << p.id[a] << " refers to unknown material " << p.material[a]);
    SINTER_VERIFY(p.id[a] >= 0, InputError, path << ": particle id " << p.id[a] << " is negative");
  }
}

/// The contact rows [first, first + count): pairs of particle ids (−1, −2 for the planes), kinds,
/// bond radii squared and indentations, checked for consistent lengths and known kinds.
struct ContactRows {
  std::vector<std::int64_t> pair;
  std::vector<int> kind;
  std::vector<double> a2, h;
};
ContactRows read_contacts(hid_t f, const std::string& path, std::size_t part, std::size_t parts) {
  H5Id gc(H5Gopen2(f, "contacts", H5P_DEFAULT), H5Gclose);
  SINTER_VERIFY(gc.ok(), InputError, path << ": group /contacts missing");
  const hsize_t m = dataset_rows<int>(gc, "kind", 1, path);
  SINTER_VERIFY(dataset_rows<std::int64_t>(gc, "pair", 2, path) == m &&
                    dataset_rows<double>(gc, "bond_radius_squared", 1, path) == m &&
                    dataset_rows<double>(gc, "indentation", 1, path) == m,
                InputError, path << ": contact datasets have inconsistent lengths");
  const hsize_t first = m * part / parts, count = m * (part + 1) / parts - first;
  ContactRows c;
  c.pair = read_dataset<std::int64_t>(gc, "pair", 2, path, first, count);
  c.kind = read_dataset<int>(gc, "kind", 1, path, first, count);
  c.a2 = read_dataset<double>(gc, "bond_radius_squared", 1, path, first, count);
  c.h = read_dataset<double>(gc, "indentation", 1, path, first, count);
  for (std::size_t q = 0; q < c.kind.size(); ++q)
    SINTER_VERIFY(c.kind[q] >= 0 && c.kind[q] <= 2, InputError,
                  path << ": contact " << first + q << " refers to an unknown particle or kind");
  return c;
}
}  // namespace

void read_snapshot(const std::string& path, Sample& s, ContactNetwork& net, MaterialTable& mats, SnapshotMeta& meta) {
  H5Id f(open_snapshot(path), H5Fclose);
  read_attributes(f, path, s, meta);
  read_materials(f, path, mats);
  read_particles(f, path, 0, ~hsize_t(0), mats.size(), s.p);
  const std::size_t n = s.p.size();
  std::unordered_map<std::int64_t, int> index;
  for (std::size_t a = 0; a < n; ++a) index[s.p.id[a]] = int(a);
  const ContactRows rows = read_contacts(f, path, 0, 1);
  const std::size_t m = rows.kind.size();
  net.clear();
  net.reserve(m);
  for (std::size_t c = 0; c < m; ++c) {
    auto it = index.find(rows.pair[2 * c]);
    SINTER_VERIFY(it != index.end(), InputError, path << ": contact " << c << " refers to an unknown particle or kind");
    int j = -1;
    if (rows.kind[c] == 0) {
      auto jt = index.find(rows.pair[2 * c + 1]);
      SINTER_VERIFY(jt != index.end(), InputError, path << ": contact " << c << " refers to an unknown particle");
      j = jt->second;
    }
    net.add(ContactKind(rows.kind[c]), it->second, j, rows.a2[c], rows.h[c]);
  }
}

namespace {
/// Runs one rank's local part of a collective read: if it throws on some rank, every rank throws
/// (that rank its own error, the others an InputError pointing to it).
template <class F>
void on_every_rank(const ProcessGroup& group, const std::string& path, F&& f) {
  fail_together<std::runtime_error>(group, f, [&] { throw InputError(path + ": cannot be read (another process says why)"); });
}

/// A contact as it travels to the ranks that own its ends: global rows, kind, a², h.
struct ContactRecord {
  int gi, gj, kind;
  double a2, h;
};
}  // namespace

void read_snapshot_part(const std::string& path, const ProcessGroup& group, Sample& owned, ContactNetwork& ends,
                        MaterialTable& mats, SnapshotMeta& meta) {
  const int P = group.size();
  hid_t fid = -1;
  on_every_rank(group, path, [&] { fid = open_snapshot(path); });
  H5Id f(fid, H5Fclose);
  int n = 0;  // particles in the file
  NodeRange own;
  ContactRows rows;
  on_every_rank(group, path, [&] {
    read_attributes(f, path, owned, meta);
    read_materials(f, path, mats);
    H5Id gp(H5Gopen2(f, "particles", H5P_DEFAULT), H5Gclose);
    SINTER_VERIFY(gp.ok(), InputError, path << ": group /particles missing");
    const hsize_t rows_in_file = dataset_rows<std::int64_t>(gp, "id", 1, path);
    SINTER_VERIFY(rows_in_file < hsize_t(std::numeric_limits<int>::max()), InputError,
                  path << ": " << rows_in_file << " particles, more than this program numbers");
    n = int(rows_in_file);
    own = group.owned_particles(n);
    read_particles(f, path, hsize_t(own.begin), hsize_t(own.size()), mats.size(), owned.p);
    rows = read_contacts(f, path, std::size_t(group.rank()), std::size_t(P));
  });
  f.close();

  // A directory of the particles' rows, spread over the ranks by id: rank id mod P knows the row of id.
  auto directory_rank = [P](std::int64_t id) { return int(id % P); };
  std::vector<std::vector<char>> send(static_cast<std::size_t>(P));
  for (int a = 0; a < own.size(); ++a)
    put_bytes(send[std::size_t(directory_rank(owned.p.id[std::size_t(a)]))],
              std::array<std::int64_t, 2>{owned.p.id[std::size_t(a)], own.begin + a});
  std::unordered_map<std::int64_t, int> row_of;
  {
    const std::vector<char> got = group.exchange(send);
    std::string duplicate;
    for (std::size_t at = 0; at < got.size();) {
      const auto e = get_bytes<std::array<std::int64_t, 2>>(got, at);
      if (!row_of.emplace(e[0], int(e[1])).second && duplicate.empty()) duplicate = std::to_string(e[0]);
    }
    on_every_rank(group, path, [&] {
      SINTER_VERIFY(duplicate.empty(), InputError, path << ": particle id " << duplicate << " appears twice");
    });
  }
  // The rows of the ids this rank's contacts name, asked of the directory.
  std::vector<std::int64_t> asked;
  for (std::size_t c = 0; c < rows.kind.size(); ++c) {
    asked.push_back(rows.pair[2 * c]);
    if (rows.kind[c] == int(ContactKind::Pair)) asked.push_back(rows.pair[2 * c + 1]);
  }
  std::sort(asked.begin(), asked.end());
  asked.erase(std::unique(asked.begin(), asked.end()), asked.end());
  for (auto& b : send) b.clear();
  std::vector<std::vector<std::size_t>> asked_of(static_cast<std::size_t>(P));  // positions in `asked`, per rank
  for (std::size_t k = 0; k < asked.size(); ++k) {
    const int q = directory_rank(asked[k]);
    put_bytes(send[std::size_t(q)], asked[k]);
    asked_of[std::size_t(q)].push_back(k);
  }
  std::vector<int> from;
  const std::vector<char> questions = group.exchange(send, &from);
  std::vector<std::vector<char>> answers(static_cast<std::size_t>(P));
  std::size_t at = 0;
  for (int q = 0; q < P; ++q)
    for (int b = 0; b < from[std::size_t(q)]; b += int(sizeof(std::int64_t))) {
      const auto it = row_of.find(get_bytes<std::int64_t>(questions, at));
      put_bytes(answers[std::size_t(q)], it == row_of.end() ? -1 : it->second);
    }
  const std::vector<char> replies = group.exchange(answers);
  std::vector<int> row_of_asked(asked.size(), -1);
  at = 0;
  for (int q = 0; q < P; ++q)
    for (std::size_t k : asked_of[std::size_t(q)]) row_of_asked[k] = get_bytes<int>(replies, at);
  auto row = [&](std::int64_t id) {
    const auto it = std::lower_bound(asked.begin(), asked.end(), id);
    return row_of_asked[std::size_t(it - asked.begin())];
  };
  // Each contact goes to the owners of its ends, in the file's order.
  for (auto& b : send) b.clear();
  std::string unknown;
  const std::size_t first_contact = group.exclusive_sum(long(rows.kind.size()));
  for (std::size_t c = 0; c < rows.kind.size(); ++c) {
    const bool pair = rows.kind[c] == int(ContactKind::Pair);
    int gi = row(rows.pair[2 * c]), gj = pair ? row(rows.pair[2 * c + 1]) : -1;
    if (gi < 0 || (pair && gj < 0)) {
      if (unknown.empty()) unknown = std::to_string(first_contact + c);
      continue;
    }
    if (pair && gj < gi) std::swap(gi, gj);  // as ContactNetwork::add orders a pair
    const ContactRecord rec{gi, gj, rows.kind[c], rows.a2[c], rows.h[c]};
    const int oi = group.owner_of_node(gi, n + 1), oj = pair ? group.owner_of_node(gj, n + 1) : oi;
    put_bytes(send[std::size_t(oi)], rec);
    if (oj != oi) put_bytes(send[std::size_t(oj)], rec);
  }
  on_every_rank(group, path, [&] {
    SINTER_VERIFY(unknown.empty(), InputError, path << ": contact " << unknown << " refers to an unknown particle");
  });
  const std::vector<char> got = group.exchange(send);
  ends.clear();
  for (at = 0; at < got.size();) {
    const auto rec = get_bytes<ContactRecord>(got, at);
    ends.i.push_back(rec.gi);
    ends.j.push_back(rec.gj);
    ends.kind.push_back(ContactKind(rec.kind));
    ends.a2.push_back(rec.a2);
    ends.h.push_back(rec.h);
  }
  owned.share = Share{true, n, own.begin, own.size(), {}, 0.0, 0.0};
  set_whole_radii(owned, group);
}

void read_snapshot_header(const std::string& path, std::size_t& n_particles, double& time, std::string* stage,
                          bool* periodic) {
  H5Id f(open_snapshot(path), H5Fclose);  // checked like a whole read (format, version, checksummed metadata)
  time = read_attr_double(f, "time", path);
  if (stage) *stage = read_attr_string(f, "stage", path);
  if (periodic) *periodic = read_attr_long(f, "periodic_xy", path) != 0;
  SINTER_VERIFY(H5Lexists(f, "particles", H5P_DEFAULT) > 0, InputError, path << ": group /particles missing");
  H5Id ds(H5Dopen2(f, "particles/id", H5P_DEFAULT), H5Dclose);
  SINTER_VERIFY(ds.ok(), InputError, path << ": dataset /particles/id missing");
  H5Id space(H5Dget_space(ds), H5Sclose);
  hsize_t dims[1] = {0};
  H5Sget_simple_extent_dims(space, dims, nullptr);
  n_particles = std::size_t(dims[0]);
}

void write_snapshot_xdmf(const std::string& h5_path, std::size_t n, double time) {
  const std::string base = fs::path(h5_path).filename().string();
  std::ostringstream x;
  x << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n"
    << "  <Grid Name=\"particles\" GridType=\"Uniform\">\n   <Time Value=\"" << time << "\"/>\n"
    << "   <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n << "\"/>\n"
    << "   <Geometry GeometryType=\"XYZ\">\n    <DataItem Dimensions=\"" << n
    << " 3\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << base << ":/particles/position</DataItem>\n"
    << "   </Geometry>\n";
  auto attr = [&](const char* name, const char* ds, const char* type, int prec) {
    x << "   <Attribute Name=\"" << name << "\" AttributeType=\"Scalar\" Center=\"Node\">\n    <DataItem Dimensions=\""
      << n << "\" NumberType=\"" << type << "\" Precision=\"" << prec << "\" Format=\"HDF\">" << base << ":" << ds
      << "</DataItem>\n   </Attribute>\n";
  };
  attr("radius", "/particles/radius", "Float", 8);
  attr("material", "/particles/material", "Int", 4);
  attr("id", "/particles/id", "Int", 8);
  attr("layer", "/particles/layer", "Int", 4);
  x << "  </Grid>\n </Domain>\n</Xdmf>\n";
  fs::path xp(h5_path);
  xp.replace_extension(".xdmf");
  write_text_atomic(xp.string(), x.str());
}

void write_collection_xdmf(const std::string& path, const std::vector<std::string>& names,
                           const std::vector<std::size_t>& n, const std::vector<double>& times) {
  std::ostringstream x;
  x << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\" xmlns:xi=\"http://www.w3.org/2001/XInclude\">\n <Domain>\n"
    << "  <Grid Name=\"snapshots\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (std::size_t k = 0; k < names.size(); ++k) {
    std::string b = names[k];
    x << "   <Grid Name=\"" << b << "\" GridType=\"Uniform\">\n    <Time Value=\"" << times[k] << "\"/>\n"
      << "    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n[k] << "\"/>\n"
      << "    <Geometry GeometryType=\"XYZ\"><DataItem Dimensions=\"" << n[k]
      << " 3\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << b << ":/particles/position</DataItem></Geometry>\n"
      << "    <Attribute Name=\"radius\" Center=\"Node\"><DataItem Dimensions=\"" << n[k]
      << "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << b << ":/particles/radius</DataItem></Attribute>\n"
      << "    <Attribute Name=\"material\" Center=\"Node\"><DataItem Dimensions=\"" << n[k]
      << "\" NumberType=\"Int\" Precision=\"4\" Format=\"HDF\">" << b << ":/particles/material</DataItem></Attribute>\n"
      << "   </Grid>\n";
  }
  x << "  </Grid>\n </Domain>\n</Xdmf>\n";
  write_text_atomic(path, x.str());
}

}  // namespace sinter
