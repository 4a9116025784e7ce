#include "app/folder_claim.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "core/error.hpp"

namespace fs = std::filesystem;

namespace sinter {

namespace {
const char* const kPrevious = "previous-run";

/// Throws on every rank when rank 0's `ok` is false; rank 0's message is `why`. A folder that cannot
/// be written is a file error (exit 4), one that is refused an input error (exit 2).
void agree(bool ok, const std::string& why, const ProcessGroup& group, bool io = false) {
  if (group.all_true(ok)) return;
  const std::string msg = group.writer() ? why : "the output folder was refused (rank 0 says why)";
  if (group.all_true(!io)) throw InputError(msg);
  throw IoError(msg);
}

bool empty_dir(const fs::path& p) {
  std::error_code ec;
  return fs::is_directory(p, ec) && fs::is_empty(p, ec);
}

/// True if root/snapshots holds a green snapshot: the first complete state of a run.
bool has_green_state(const fs::path& root) {
  std::error_code ec;
  if (!fs::is_directory(root / "snapshots", ec)) return false;
  for (const auto& e : fs::directory_iterator(root / "snapshots", ec)) {
    const std::string n = e.path().filename().string();
    if (n.size() > 9 && n.compare(n.size() - 9, 9, "_green.h5") == 0) return true;
  }
  return false;
}
}  // namespace

FolderLock::FolderLock(const fs::path& root, const ProcessGroup& group) {
  std::string why;
  bool io = false;
  if (group.writer()) {
    std::error_code ec;
    // The folder as OutputFolder makes it, with its message, so that an impossible folder is
    // reported the same whichever comes first.
    fs::create_directories(root / "snapshots", ec);
    const fs::path file = root / file_name();
    if (ec) {
      why = "cannot create output folder " + (root / "snapshots").string() + ": " + ec.message();
      io = true;
    } else if ((fd_ = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644)) < 0) {
      why = "output folder " + root.string() + " is not writable (the lock file " + file.string() + ": " +
            std::strerror(errno) + ")";
      io = true;
    } else if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      std::ifstream in(file);
      std::string pid;
      std::getline(in, pid);
      why = root.string() + " is in use by another sinter run (pid " + (pid.empty() ? "unknown" : pid) +
            "): wait for it to end, or give another --output";
      ::close(fd_);
      fd_ = -1;
    } else {
      const std::string pid = std::to_string(::getpid()) + "\n";
      if (::ftruncate(fd_, 0) != 0 || ::write(fd_, pid.data(), pid.size()) != ssize_t(pid.size())) {
        why = "cannot write the lock file " + file.string() + ": " + std::strerror(errno);
        io = true;
      }
    }
  }
  agree(why.empty(), why, group, io);
}

FolderLock::~FolderLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the flock; the file stays (removing it would race a new run)
}

namespace {
/// The entries of root that belong to a run: everything but the lock, previous-run and empty folders.
std::vector<fs::path> result_entries(const fs::path& root) {
  std::vector<fs::path> found;
  std::error_code ec;
  if (!fs::is_directory(root, ec)) return found;
  for (const auto& e : fs::directory_iterator(root, ec)) {
    const std::string n = e.path().filename().string();
    if (n == FolderLock::file_name() || n == kPrevious || empty_dir(e.path())) continue;
    found.push_back(e.path());
  }
  std::sort(found.begin(), found.end());
  return found;
}
}  // namespace

std::vector<std::string> run_results_in(const fs::path& root) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const fs::path& p : result_entries(root))
    names.push_back(p.filename().string() + (fs::is_directory(p, ec) ? "/" : ""));
  return names;
}

void claim_folder(const fs::path& root, FolderUse use, const ProcessGroup& group) {
  std::string why;
  if (group.writer()) {
    const std::vector<fs::path> found = result_entries(root);
    if (!found.empty() && use == FolderUse::Fresh) {
      const std::vector<std::string> names = run_results_in(root);
      std::ostringstream os;
      os << root.string() << " holds the results of another run (";
      for (std::size_t k = 0; k < names.size() && k < 6; ++k) os << (k ? ", " : "") << names[k];
      if (names.size() > 6) os << ", ...";
      os << "): continue it with --resume (sinter run), replace it with --overwrite (the old results are moved to "
         << (root / kPrevious).string() << " and deleted once the new run has written its green state), or give "
         << "another --output";
      why = os.str();
    } else if (!found.empty()) {
      std::error_code ec;
      const fs::path aside = root / kPrevious;
      // An earlier overwrite that never reached its green state left previous-run as the last
      // complete results: then what lies beside it is that incomplete attempt, and goes.
      const bool keep_aside = fs::exists(aside, ec) && !has_green_state(root);
      if (!keep_aside) {
        fs::remove_all(aside, ec);
        fs::create_directories(aside, ec);
      }
      for (const fs::path& p : found) {
        if (keep_aside) fs::remove_all(p, ec);
        else fs::rename(p, aside / p.filename(), ec);
        if (ec) {
          why = "cannot move " + p.string() + " aside into " + aside.string() + ": " + ec.message();
          break;
        }
      }
      fs::create_directories(root / "snapshots", ec);  // the run's folder as OutputFolder made it
    }
  }
  agree(why.empty(), why, group);
}

void drop_previous_run(const fs::path& root, const ProcessGroup& group) {
  if (!group.writer()) return;
  std::error_code ec;
  fs::remove_all(root / kPrevious, ec);
}

}  // namespace sinter
