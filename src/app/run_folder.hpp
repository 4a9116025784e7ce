#pragma once
/// The output folder of a run (snapshots, their XDMF, the checkpoint) and its log.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "app/stage.hpp"
#include "io/history.hpp"
#include "core/process_group.hpp"

namespace sinter {

/// Output folder of a run: log, history, snapshots. In a distributed run rank 0 alone writes
/// (`writer`); the others only read what it wrote before a barrier.
struct OutputFolder {
  std::filesystem::path root;
  ProcessGroup group;
  bool writer = true;
  /// Creates root/snapshots (rank 0) and checks that it is writable (collective).
  OutputFolder(const std::string& dir, const ProcessGroup& g);
  /// The sintering checkpoint (one file, replaced atomically; not part of the snapshot series).
  std::filesystem::path checkpoint() const { return root / "checkpoint.h5"; }
  /// The last good state written after a numerical failure (not part of the series either).
  std::filesystem::path failed() const { return root / "snapshots" / "failed_last_good.h5"; }
  /// root/snapshots/NNN_what.h5.
  std::filesystem::path snapshot(int index, const std::string& what) const;
  /// Snapshots in order of their index prefix.
  std::vector<std::filesystem::path> snapshots() const;

  /// Writes a snapshot of the series: collectively on several processes (parallel HDF5), then its
  /// XDMF and the collection snapshots.xdmf (rank 0).
  void save(const std::filesystem::path& file, const StateRef& st) const;
  /// Writes the checkpoint (outside the series), collectively like save.
  void save_checkpoint(const StateRef& st) const;
  /// Writes the last good state after a failure to failed(): rank 0 alone, serially (the other ranks
  /// need not be at the same point of the run when one of them fails), or, for a distributed state
  /// (Sample::share), all ranks together (its failures are collective: every rank is here).
  void save_failed(const StateRef& st) const;

 private:
  void create() const;
  void update_collection() const;
};

struct CaseSettings;
class RunRecord;

/// Prints and logs a line (rank 0 of a distributed run; the others say nothing).
class RunLog {
 public:
  /// Opens root/log.txt (rank 0), appending to it if `append`, and begins it with the run's origin
  /// (log_header: version, commit, command line, case hash, backend, PETSc options). The log is
  /// named to `record` (if any), which ends it with the run's warnings.
  RunLog(const OutputFolder& out, bool append, bool quiet, const CaseSettings& cs, RunRecord* record);
  /// Prints (unless quiet) and logs a line.
  void operator()(const std::string& line);
  /// Logs a line without printing it.
  void note(const std::string& line);

 private:
  std::unique_ptr<LogFile> log_;
  bool quiet_;
};

}  // namespace sinter
