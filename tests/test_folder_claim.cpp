// An output folder belongs to one run (app/folder_claim.hpp): the lock refuses a second holder with
// its pid, a fresh run refuses another run's results, an overwrite moves them aside and keeps the
// last complete results until the new run has its green state.
#include <gtest/gtest.h>

#include <sys/file.h>
#include <fcntl.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "app/folder_claim.hpp"
#include "core/error.hpp"

using namespace sinter;
namespace fs = std::filesystem;

namespace {

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::path(SINTER_TEST_TMP) / "folder_claim" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void touch(const fs::path& p, const std::string& text = "x") {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::string s;
  std::getline(in, s);
  return s;
}

}  // namespace

TEST(FolderClaim, EmptyOrNewFolderIsClaimedAsItIs) {
  const fs::path d = fresh_dir("empty");
  fs::create_directories(d / "snapshots");  // OutputFolder makes it before the claim
  EXPECT_TRUE(run_results_in(d).empty());
  EXPECT_NO_THROW(claim_folder(d, FolderUse::Fresh, ProcessGroup()));
  EXPECT_NO_THROW(claim_folder(d / "not-yet", FolderUse::Fresh, ProcessGroup()));
}

TEST(FolderClaim, FreshRunRefusesAnotherRunsResultsAndTouchesNothing) {
  const fs::path d = fresh_dir("refuse");
  touch(d / "log.txt", "old log");
  touch(d / "snapshots" / "000_green.h5", "old green");
  touch(d / "reduction_stop3" / "history.csv");
  EXPECT_EQ(run_results_in(d), (std::vector<std::string>{"log.txt", "reduction_stop3/", "snapshots/"}));
  try {
    claim_folder(d, FolderUse::Fresh, ProcessGroup());
    FAIL() << "a folder with results was claimed";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("holds the results of another run (log.txt, reduction_stop3/, snapshots/)"), std::string::npos) << m;
    EXPECT_NE(m.find("--resume"), std::string::npos) << m;
    EXPECT_NE(m.find("--overwrite"), std::string::npos) << m;
  }
  EXPECT_EQ(read(d / "log.txt"), "old log");
  EXPECT_EQ(read(d / "snapshots" / "000_green.h5"), "old green");
}

TEST(FolderClaim, OverwriteMovesResultsAsideUntilTheGreenStateExists) {
  const fs::path d = fresh_dir("overwrite");
  touch(d / "log.txt", "old log");
  touch(d / "stale.json");
  touch(d / "snapshots" / "000_green.h5", "old green");
  claim_folder(d, FolderUse::Overwrite, ProcessGroup());
  EXPECT_TRUE(run_results_in(d).empty());
  EXPECT_TRUE(fs::is_directory(d / "snapshots"));  // ready for the new run
  EXPECT_EQ(read(d / "previous-run" / "log.txt"), "old log");
  EXPECT_EQ(read(d / "previous-run" / "snapshots" / "000_green.h5"), "old green");
  EXPECT_TRUE(fs::exists(d / "previous-run" / "stale.json"));

  // The new run dies before its green state: a second overwrite keeps previous-run (the last
  // complete results) and removes the incomplete attempt beside it.
  touch(d / "log.txt", "attempt that died");
  claim_folder(d, FolderUse::Overwrite, ProcessGroup());
  EXPECT_EQ(read(d / "previous-run" / "log.txt"), "old log");
  EXPECT_FALSE(fs::exists(d / "log.txt"));

  // A run that got to its green state: an overwrite now replaces previous-run with it.
  touch(d / "log.txt", "complete run");
  touch(d / "snapshots" / "000_green.h5", "new green");
  claim_folder(d, FolderUse::Overwrite, ProcessGroup());
  EXPECT_EQ(read(d / "previous-run" / "log.txt"), "complete run");
  drop_previous_run(d, ProcessGroup());
  EXPECT_FALSE(fs::exists(d / "previous-run"));
}

TEST(FolderClaim, LockRefusesASecondHolderWithItsPid) {
  const fs::path d = fresh_dir("lock");
  {
    FolderLock first(d, ProcessGroup());
    EXPECT_EQ(read(d / FolderLock::file_name()), std::to_string(::getpid()));
    // flock locks belong to the open file description: a second open in this process conflicts
    // like another process would.
    try {
      FolderLock second(d, ProcessGroup());
      FAIL() << "the lock was taken twice";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("in use by another sinter run (pid " + std::to_string(::getpid()) + ")"),
                std::string::npos) << e.what();
    }
  }
  EXPECT_NO_THROW(FolderLock again(d, ProcessGroup()));  // released with its holder
}
