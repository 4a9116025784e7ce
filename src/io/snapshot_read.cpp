// Reading snapshots: the whole file on one process, one rank's part of it for a distributed run,
// or only the header for a listing; every dataset's shape and size is checked against the file.
#include <hdf5.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>
#include <unordered_map>

#include "core/error.hpp"
#include "io/h5.hpp"
#include "io/snapshot.hpp"
#include "io/snapshot_hdf5.hpp"
#include "parallel/partition.hpp"

namespace fs = std::filesystem;

namespace sinter {

using namespace snapshot_hdf5;

bool is_snapshot_name(const std::string& n) {
  return n.size() > 4 && std::isdigit(static_cast<unsigned char>(n[0])) && n.compare(n.size() - 3, 3, ".h5") == 0 &&
         n.find('.') == n.size() - 3;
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

}  // namespace sinter
