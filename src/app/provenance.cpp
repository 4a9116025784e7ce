#include "app/provenance.hpp"

#include <cstdio>
#include <cstdlib>

#include "core/error.hpp"
#include "io/case_file.hpp"
#include "io/history.hpp"
#include "sinter_version.hpp"  // generated at build time (cmake/sinter_version.cmake)

namespace sinter {

std::string program_version() { return SINTER_VERSION_STRING; }
std::string program_commit() { return SINTER_GIT_COMMIT; }
std::string version_line() { return "sinter " + program_version() + " (commit " + program_commit() + ")"; }

namespace {
/// A word of a command line as a shell would need it to give the same argument back.
std::string shell_word(const std::string& w) {
  if (!w.empty() && w.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789"
                                        "-_=+.,:/@%^") == std::string::npos)
    return w;
  std::string q = "'";
  for (char c : w) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string joined(const std::vector<std::string>& words) {
  std::string s;
  for (const auto& w : words) s += (s.empty() ? "" : " ") + shell_word(w);
  return s;
}
}  // namespace

RunRecord::RunRecord(int argc, const char* const* argv, std::vector<std::string> petsc_args)
    : petsc_args_(std::move(petsc_args)) {
  std::vector<std::string> words(argv, argv + argc);
  command_line_ = joined(words);
}

void RunRecord::warn(const std::string& what) {
  std::fprintf(stderr, "warning: %s\n", what.c_str());
  std::fflush(stderr);
  warnings_.push_back(what);
}

void RunRecord::add_log(const std::string& path) {
  for (const auto& l : logs_)
    if (l == path) return;
  logs_.push_back(path);
}

void RunRecord::close_logs() {
  for (const auto& path : logs_) try {
      LogFile log(path, true);
      log.line(warnings_.empty() ? std::string("warnings: none")
                                 : "warnings (also printed on stderr): " + std::to_string(warnings_.size()));
      for (const auto& w : warnings_)  // the case file's warnings carry their own "warning:" after the key
        log.line(w.find("warning:") == std::string::npos ? "warning: " + w : w);
    } catch (const IoError&) {
      // The warnings were printed already; a log that cannot be reopened must not fail a run that
      // has finished (or replace the error it ends with).
    }
  logs_.clear();
}

std::vector<std::string> log_header(const CaseSettings& cs, const RunRecord* record) {
  const char* env = std::getenv("PETSC_OPTIONS");
  const std::string given = record ? joined(record->petsc_args()) : std::string();
  std::string petsc = "command line [" + given + "], PETSC_OPTIONS [" + (env ? env : "") + "], case file [" +
                      cs.solver.petsc_options + "]";
  return {version_line(),
          "command line: " + (record ? record->command_line() : std::string("(not recorded)")),
          "case: " + cs.file + " (hash " + case_hash(cs.file) + ")",
          "backend: " + cs.solver.backend,
          "petsc options: " + petsc};
}

}  // namespace sinter
