#pragma once
/// An output folder belongs to one run: a lock refuses a second run while one is active, and a new
/// run refuses a folder that holds another run's results unless asked to resume or overwrite. An
/// overwrite moves the old results aside (OUTPUT/previous-run) and deletes them only once the new
/// run has written its first complete state, so nothing is lost by a run that dies early.
#include <filesystem>
#include <string>
#include <vector>

#include "core/process_group.hpp"

namespace sinter {

/// The lock of an output folder (flock on OUTPUT/.sinter.lock, which holds the owner's pid), held
/// by rank 0 for the object's lifetime. Collective: on several processes every rank throws when
/// rank 0 could not take it.
class FolderLock {
 public:
  /// Takes the lock of `root` (created if missing); throws InputError naming the holder's pid
  /// when another process holds it.
  FolderLock(const std::filesystem::path& root, const ProcessGroup& group);
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

  /// The lock file's name inside an output folder.
  static const char* file_name() { return ".sinter.lock"; }

 private:
  int fd_ = -1;
};

/// What a new run does with a folder that holds results.
enum class FolderUse {
  Fresh,     ///< refuse a folder with results (the default of `sinter run` and `sinter pack`)
  Overwrite  ///< move them to OUTPUT/previous-run until the new run's first state is written
};

/// The entries of `root` that are another run's results (log, tables, snapshots, checkpoint,
/// reduction folders), for the message that refuses the folder; empty when it holds none.
std::vector<std::string> run_results_in(const std::filesystem::path& root);

/// Makes `root` ready for a new run (rank 0 works, every rank gets the outcome): with Fresh,
/// throws InputError (exit 2) if it holds results, naming them, --resume and --overwrite; with
/// Overwrite, moves them into root/previous-run. Call with the folder locked, before anything is
/// written into it.
void claim_folder(const std::filesystem::path& root, FolderUse use, const ProcessGroup& group);

/// Deletes root/previous-run (rank 0): the new run has written its first complete state.
void drop_previous_run(const std::filesystem::path& root, const ProcessGroup& group);

}  // namespace sinter
