// A run resumed from a mid-run snapshot ends identical (bit for bit) to an uninterrupted run.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "app/pipeline.hpp"
#include "core/error.hpp"
#include "io/snapshot.hpp"

using namespace sinter;
namespace fs = std::filesystem;

namespace {
fs::path make_case(const std::string& name) {
  const fs::path dir = fs::path(SINTER_TEST_TMP) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ifstream in(std::string(SINTER_SOURCE_DIR) + "/cases/small/case.toml");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto rep = [&](const std::string& a, const std::string& b) { text.replace(text.find(a), a.size(), b); };
  rep("particles = 500", "particles = 250");
  rep("lateral_size = 2.5e-6", "lateral_size = 2.0e-6");
  rep("stops = [0.45, 0.40, 0.35]", "stops = [0.47, 0.44, 0.42]");
  std::ofstream(dir / "case.toml") << text;
  return dir;
}

/// The final stops of two runs hold the same state, bit for bit (step, time, plate, positions,
/// contacts and bond radii, porosity).
void expect_same_final_stop(const fs::path& a, const fs::path& b) {
  Sample sa, sb;
  ContactNetwork na, nb;
  MaterialTable ma, mb;
  SnapshotMeta xa, xb;
  read_snapshot((a / "output/snapshots/003_stop.h5").string(), sa, na, ma, xa);
  read_snapshot((b / "output/snapshots/003_stop.h5").string(), sb, nb, mb, xb);
  EXPECT_EQ(sa.step, sb.step);
  EXPECT_EQ(sa.time, sb.time);
  EXPECT_EQ(sa.box.top_z, sb.box.top_z);
  ASSERT_EQ(sa.p.size(), sb.p.size());
  for (std::size_t i = 0; i < sa.p.size(); ++i) ASSERT_EQ(sa.p.x[i], sb.p.x[i]) << "particle " << i;
  ASSERT_EQ(na.size(), nb.size());
  for (std::size_t c = 0; c < na.size(); ++c) {
    ASSERT_EQ(na.a2[c], nb.a2[c]);
    ASSERT_EQ(na.i[c], nb.i[c]);
  }
  EXPECT_EQ(xa.porosity, xb.porosity);
}
}  // namespace

TEST(Resume, ResumedRunEndsIdentical) {
  RunOptions opt;
  opt.quiet = true;
  const fs::path a = make_case("resume_a"), b = make_case("resume_b");
  ASSERT_EQ(run_case(load_case(a.string()), opt), 0);
  ASSERT_EQ(run_case(load_case(b.string()), opt), 0);
  // Simulate a crash after stop 1: remove the later snapshots, then resume.
  fs::remove(b / "output/snapshots/002_stop.h5");
  fs::remove(b / "output/snapshots/003_stop.h5");
  opt.resume = true;
  ASSERT_EQ(run_case(load_case(b.string()), opt), 0);
  expect_same_final_stop(a, b);
  // The resumed history has one row per step, as the uninterrupted one.
  auto rows = [](const fs::path& p) {
    std::ifstream in(p);
    return std::count(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>(), '\n');
  };
  EXPECT_EQ(rows(a / "output/history.csv"), rows(b / "output/history.csv"));
}

TEST(Resume, RefusesSnapshotsOfAnotherCase) {
  RunOptions opt;
  opt.quiet = true;
  const fs::path a = make_case("resume_c");
  ASSERT_EQ(run_case(load_case(a.string()), opt), 0);
  std::ofstream(a / "case.toml", std::ios::app) << "\n# edited\n";
  opt.resume = true;
  try {
    run_case(load_case(a.string()), opt);
    FAIL() << "resume with a changed case file must be refused";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("different case file"), std::string::npos) << e.what();
  }
}

// An unreadable checkpoint (here: garbage bytes) is reported and passed over: the run resumes from
// the newest snapshot and still ends identical to an uninterrupted run.
TEST(Resume, PassesOverAnUnreadableCheckpoint) {
  RunOptions opt;
  opt.quiet = true;
  const fs::path a = make_case("resume_d"), b = make_case("resume_e");
  ASSERT_EQ(run_case(load_case(a.string()), opt), 0);
  ASSERT_EQ(run_case(load_case(b.string()), opt), 0);
  EXPECT_FALSE(fs::exists(b / "output/checkpoint.h5"));  // a finished run leaves none
  fs::remove(b / "output/snapshots/002_stop.h5");
  fs::remove(b / "output/snapshots/003_stop.h5");
  std::ofstream(b / "output/checkpoint.h5") << "not an HDF5 file";
  opt.resume = true;
  ASSERT_EQ(run_case(load_case(b.string()), opt), 0);
  expect_same_final_stop(a, b);
  std::ifstream log(b / "output/log.txt");
  const std::string text((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("ignoring the checkpoint"), std::string::npos);
}

// A checkpoint newer than the snapshots but written for another case file is refused, naming it.
TEST(Resume, RefusesACheckpointOfAnotherCase) {
  RunOptions opt;
  opt.quiet = true;
  const fs::path a = make_case("resume_f"), b = make_case("resume_g");
  std::ofstream(a / "case.toml", std::ios::app) << "\n# another case\n";
  ASSERT_EQ(run_case(load_case(a.string()), opt), 0);
  ASSERT_EQ(run_case(load_case(b.string()), opt), 0);
  fs::remove(b / "output/snapshots/002_stop.h5");
  fs::remove(b / "output/snapshots/003_stop.h5");
  fs::copy_file(a / "output/snapshots/003_stop.h5", b / "output/checkpoint.h5");  // a later sintering state
  opt.resume = true;
  try {
    run_case(load_case(b.string()), opt);
    FAIL() << "a checkpoint of another case must be refused";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("checkpoint.h5"), std::string::npos) << m;
    EXPECT_NE(m.find("different case file"), std::string::npos) << m;
  }
}
