#pragma once
/// Where a run's results come from: the program's version and commit, the command line and PETSc
/// options as given (the head of every log.txt), and the warnings that went to stderr (its end).
#include <string>
#include <vector>

namespace sinter {

struct CaseSettings;

/// The program's version (CMake's project version), e.g. "0.1.0".
std::string program_version();
/// The git commit the program was built from ("-dirty" with uncommitted changes; "unknown" when
/// it was built outside a git checkout).
std::string program_commit();
/// What `sinter --version` prints: "sinter 0.1.0 (commit 5aa3ecc1a2b3)".
std::string version_line();

/// The origin of one invocation and its warnings. main makes one and hands it to the run through
/// RunOptions::record; a run's logs name their files here, and close_logs ends each with the
/// warnings. Only the process that writes the logs (rank 0) keeps any.
class RunRecord {
 public:
  RunRecord() = default;
  /// argv as typed (quoted where a word needs it) and the options after "--" (PETSc's).
  RunRecord(int argc, const char* const* argv, std::vector<std::string> petsc_args);

  const std::string& command_line() const { return command_line_; }
  const std::vector<std::string>& petsc_args() const { return petsc_args_; }

  /// Prints "warning: what" on stderr and keeps it for the end of the logs.
  void warn(const std::string& what);
  /// Keeps a warning printed elsewhere (the case file's, in its own format) for the end of the logs.
  void keep(const std::string& what) { warnings_.push_back(what); }
  const std::vector<std::string>& warnings() const { return warnings_; }

  /// A log file this run writes: close_logs appends the warnings to it.
  void add_log(const std::string& path);
  /// Ends every log of the run with its warnings (also when the run failed); once.
  void close_logs();

 private:
  std::string command_line_ = "(not recorded)";
  std::vector<std::string> petsc_args_;
  std::vector<std::string> warnings_;
  std::vector<std::string> logs_;
};

/// The first lines of a log: version and commit, command line, case file and hash, backend and
/// the PETSc options (command line, PETSC_OPTIONS, the case file's). `record` may be null (a run
/// made by a library caller): the command line is then "(not recorded)".
std::vector<std::string> log_header(const CaseSettings& cs, const RunRecord* record);

}  // namespace sinter
