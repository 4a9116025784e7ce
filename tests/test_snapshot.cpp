// HDF5 snapshots: exact round trip, and clear errors for truncated, foreign and future files.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <filesystem>
#include <cstring>
#include <fstream>
#include <utility>

#include "core/error.hpp"
#include "io/snapshot.hpp"
#include "test_support.hpp"

using namespace sinter;
namespace fs = std::filesystem;

namespace {
std::string tmp(const std::string& name) {
  fs::create_directories(SINTER_TEST_TMP);
  return std::string(SINTER_TEST_TMP) + "/" + name;
}
std::string read_error(const std::string& path) {
  Sample s;
  ContactNetwork net;
  MaterialTable m;
  SnapshotMeta meta;
  try {
    read_snapshot(path, s, net, m, meta);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}
/// Writes a valid snapshot of a small sintering state to path (each test its own file: ctest runs
/// the tests of this file as separate processes, in parallel and in any order).
void write_example(const std::string& path) {
  test::SinteringStart st(200, 2.5e-6, 1);
  SnapshotMeta meta;
  meta.stage = "sintering";
  write_snapshot(path, st.s, st.net, test::two_materials(), meta);
}
}  // namespace

TEST(Snapshot, RoundTripIsExact) {
  test::SinteringStart st(200, 2.5e-6, 1);
  const Sample& s = st.s;
  const ContactNetwork& net = st.net;
  SnapshotMeta meta;
  meta.stage = "sintering";
  meta.dt_next = 1.25;
  meta.stops_done = 2;
  const std::string f = tmp("roundtrip.h5");
  write_snapshot(f, s, net, test::two_materials(), meta);
  EXPECT_FALSE(fs::exists(f + ".tmp"));
  Sample r;
  ContactNetwork rn;
  MaterialTable rm;
  SnapshotMeta rmeta;
  read_snapshot(f, r, rn, rm, rmeta);
  ASSERT_EQ(r.p.size(), s.p.size());
  for (std::size_t i = 0; i < s.p.size(); ++i) {
    EXPECT_EQ(r.p.x[i], s.p.x[i]);
    EXPECT_EQ(r.p.id[i], s.p.id[i]);
    EXPECT_EQ(r.p.radius[i], s.p.radius[i]);
  }
  ASSERT_EQ(rn.size(), net.size());
  for (std::size_t c = 0; c < net.size(); ++c) {
    EXPECT_EQ(rn.i[c], net.i[c]);
    EXPECT_EQ(rn.j[c], net.j[c]);
    EXPECT_EQ(rn.a2[c], net.a2[c]);
    EXPECT_EQ(rn.h[c], net.h[c]);
  }
  EXPECT_EQ(r.time, s.time);
  EXPECT_EQ(r.step, s.step);
  EXPECT_EQ(r.box.top_z, s.box.top_z);
  EXPECT_EQ(rmeta.dt_next, 1.25);
  EXPECT_EQ(rmeta.stops_done, 2);
  EXPECT_EQ(rm.items[1].name, "YSZ");
  EXPECT_EQ(rm.items[1].phase, Phase::Ionic);
  std::size_t count = 0;
  double time = -1.0;
  read_snapshot_header(f, count, time);
  EXPECT_EQ(count, s.p.size());
  EXPECT_EQ(time, s.time);
}

// A temporary file left by a run killed while writing (a truncated snapshot at NAME.h5.tmp) does not
// leak into the next write: HDF5's core driver would load it into its image, which was then shorter
// than the file written from it (found by a kill-and-resume trial under AddressSanitizer).
TEST(Snapshot, LeftoverTemporaryFileDoesNotLeakIntoTheWrite) {
  const std::string source = tmp("leftover_source.h5"), f = tmp("leftover.h5");
  write_example(source);
  std::ifstream in(source, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::ofstream(f + ".tmp", std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  write_example(f);  // failed before: the image kept was the leftover's half-size buffer
  EXPECT_FALSE(fs::exists(f + ".tmp"));
  EXPECT_EQ(read_error(f), "no error");
  // The same state as the clean file (not the same bytes: HDF5 stores the objects' modification times).
  Sample a, b;
  ContactNetwork na, nb;
  MaterialTable ma, mb;
  SnapshotMeta ta, tb;
  read_snapshot(source, a, na, ma, ta);
  read_snapshot(f, b, nb, mb, tb);
  EXPECT_EQ(b.p.x, a.p.x);
  EXPECT_EQ(b.p.id, a.p.id);
  EXPECT_EQ(nb.a2, na.a2);
  EXPECT_EQ(nb.i, na.i);
}

TEST(Snapshot, TruncatedFileIsRefused) {
  const std::string f = tmp("truncated_source.h5"), t = tmp("truncated.h5");
  write_example(f);
  std::ifstream in(f, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(bytes.size(), 100u);
  std::ofstream(t, std::ios::binary) << bytes.substr(0, bytes.size() / 3);
  const std::string e = read_error(t);
  EXPECT_NE(e.find(t), std::string::npos) << e;
  EXPECT_TRUE(e.find("not an HDF5 file") != std::string::npos || e.find("cannot") != std::string::npos ||
              e.find("corrupted") != std::string::npos || e.find("missing") != std::string::npos)
      << e;
}

TEST(Snapshot, ForeignAndFutureFilesAreRefused) {
  const std::string foreign = tmp("foreign.h5");
  hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
  H5Pset_libver_bounds(fapl, H5F_LIBVER_V110, H5F_LIBVER_V110);
  hid_t f = H5Fcreate(foreign.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
  H5Fclose(f);
  H5Pclose(fapl);
  EXPECT_EQ(read_error(foreign), foreign + ": not a sinter snapshot");
  // An HDF5 file of the old format (no metadata checksums), as written by version 1 snapshots.
  const std::string old = tmp("old_format.h5");
  f = H5Fcreate(old.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  H5Fclose(f);
  EXPECT_NE(read_error(old).find("HDF5 superblock version 0, without metadata checksums"), std::string::npos)
      << read_error(old);
  const std::string future = tmp("future.h5");
  write_example(future);
  f = H5Fopen(future.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  hid_t a = H5Aopen(f, "version", H5P_DEFAULT);
  const long long v = 99;
  H5Awrite(a, H5T_NATIVE_LLONG, &v);
  H5Aclose(a);
  H5Fclose(f);
  EXPECT_EQ(read_error(future), future + ": snapshot format version 99, this program reads version 2");
  EXPECT_EQ(read_error(tmp("missing.h5")), "snapshot not found: " + tmp("missing.h5"));
}

// Inputs found by fuzzing the snapshot reader (tools/fuzz.sh) are refused with an InputError: a
// dataset header claiming 26 TB of rows, and a corrupted object header of the old file format on
// which HDF5 1.10.8 itself overflowed a buffer (refused now before any object header is read).
TEST(Snapshot, FuzzFindingsAreRefused) {
  for (const char* name : {"snapshot_huge_dataset.h5", "snapshot_hdf5_header_overflow.h5"}) {
    const std::string path = std::string(SINTER_SOURCE_DIR) + "/tests/fuzz_regressions/" + name;
    ASSERT_TRUE(fs::exists(path)) << path;
    const std::string e = read_error(path);
    EXPECT_NE(e.find(path), std::string::npos) << e;
  }
}

// A write that cannot fit is refused before it starts, with the sizes (statvfs of the folder).
TEST(Snapshot, WriteLargerThanTheFreeSpaceIsRefused) {
  const std::string dir = std::string(SINTER_TEST_TMP);
  fs::create_directories(dir);
  EXPECT_NO_THROW(require_free_space(dir, 1.0, "a byte"));
  try {
    require_free_space(dir, 1e21, "the test file");  // a zettabyte
    FAIL() << "not refused";
  } catch (const IoError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("the test file needs 1e+12 GB in " + dir + ", only "), std::string::npos) << m;
    EXPECT_NE(m.find("GB free (disk full?)"), std::string::npos) << m;
  }
}

namespace {
/// The file offset and size of the first chunk of dataset `name` in path (HDF5's chunk index).
std::pair<haddr_t, hsize_t> first_chunk(const std::string& path, const char* name) {
  hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  hid_t ds = H5Dopen2(f, name, H5P_DEFAULT);
  hsize_t offset[2] = {0, 0}, size = 0;
  unsigned mask = 0;
  haddr_t addr = HADDR_UNDEF;
  hid_t space = H5Dget_space(ds);
  H5Dget_chunk_info(ds, space, 0, offset, &mask, &addr, &size);
  H5Sclose(space);
  H5Dclose(ds);
  H5Fclose(f);
  return {addr, size};
}
/// Flips the bits of the byte at `at` of path.
void flip_byte(const std::string& path, std::uint64_t at) {
  std::fstream io(path, std::ios::in | std::ios::out | std::ios::binary);
  io.seekg(std::streamoff(at));
  char c = 0;
  io.get(c);
  io.seekp(std::streamoff(at));
  io.put(char(~c));
}
}  // namespace

// Every dataset carries HDF5's Fletcher32 checksum: chunked, its one chunk (a small state) holding
// exactly the data plus the 4-byte checksum.
TEST(Snapshot, EveryDatasetIsChecksummed) {
  const std::string f = tmp("checksummed.h5");
  write_example(f);
  hid_t file = H5Fopen(f.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  for (const char* name : {"particles/id", "particles/position", "particles/radius", "particles/material",
                           "particles/species", "particles/layer", "contacts/pair", "contacts/kind",
                           "contacts/bond_radius", "contacts/bond_radius_squared", "contacts/indentation",
                           "materials/density"}) {
    hid_t ds = H5Dopen2(file, name, H5P_DEFAULT);
    ASSERT_GE(ds, 0) << name;
    hid_t dcpl = H5Dget_create_plist(ds), space = H5Dget_space(ds), type = H5Dget_type(ds);
    unsigned flags = 0;
    EXPECT_EQ(H5Pget_layout(dcpl), H5D_CHUNKED) << name;
    EXPECT_GE(H5Pget_filter_by_id2(dcpl, H5Z_FILTER_FLETCHER32, &flags, nullptr, nullptr, 0, nullptr, nullptr), 0)
        << name << " has no checksum";
    const hsize_t data_bytes = hsize_t(H5Sget_simple_extent_npoints(space)) * H5Tget_size(type);
    EXPECT_GT(data_bytes, 0u) << name;
    EXPECT_EQ(first_chunk(f, name).second, data_bytes + 4) << name;
    H5Tclose(type);
    H5Sclose(space);
    H5Pclose(dcpl);
    H5Dclose(ds);
  }
  H5Fclose(file);
}

// A flipped bit in a dataset's data (outside every header) is refused, naming the file and the
// dataset; the same file before the flip reads.
TEST(Snapshot, FlippedBitInTheDataIsRefusedByItsChecksum) {
  for (const char* name : {"particles/radius", "contacts/bond_radius_squared", "particles/id"}) {
    const std::string f = tmp(std::string("bitflip_") + (std::strchr(name, '/') + 1) + ".h5");
    write_example(f);
    ASSERT_EQ(read_error(f), "no error");
    const auto [addr, size] = first_chunk(f, name);
    ASSERT_NE(addr, HADDR_UNDEF) << name;
    ASSERT_GT(size, 12u) << name;
    flip_byte(f, addr + 9);  // a byte of the second value
    EXPECT_EQ(read_error(f), f + ": dataset /" + name + " fails its checksum (corrupted data)");
  }
}
