// Writing snapshots: the datasets of one file (fill_snapshot), built in memory and written by
// checked plain writes on one process, or written collectively through MPI-IO on several.
#include <hdf5.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>

#include "core/error.hpp"
#include "io/durable_file.hpp"
#include "io/h5.hpp"
#include "io/snapshot.hpp"
#include "io/snapshot_hdf5.hpp"
#include "parallel/partition.hpp"

namespace fs = std::filesystem;

namespace sinter {

using namespace snapshot_hdf5;

namespace {
/// Keeps the core driver's memory image of a file when HDF5 closes it (H5Fget_file_image of HDF5
/// 1.10.8 returns an image whose superblock checksum is wrong for the 1.10 format: HDF5 issue
/// #1915, fixed in later releases; the image at close is the real closed file).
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

/// The bytes by which the core driver grows a file's memory image: the whole snapshot's size (its
/// datasets' bytes and room for the metadata), so that the image is allocated once instead of
/// being copied into a larger buffer as each checksummed chunk is added.
std::size_t image_increment(const Sample& s, const ContactNetwork& net) {
  return std::size_t(s.p.size()) * 52 + std::size_t(net.size()) * 44 + (std::size_t(1) << 20);
}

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
                      H5Pset_fapl_core(fapl, image_increment(s, net), 0) >= 0 && H5Pset_file_image_callbacks(fapl, &cb) >= 0,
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

}  // namespace sinter
