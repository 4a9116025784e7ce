#pragma once
/// The linear-solver backends by name: one table (backend_registry.cpp) whose rows hold a backend's
/// name, description, what it supports, its factory, the parser of its [solver] keys, its memory
/// model and its answers to the questions callers would otherwise ask by comparing names.
/// Nothing outside this table and the backends' own files compares or lists backend names.
#include <memory>
#include <string>
#include <vector>

#include "core/process_group.hpp"
#include "solvers/linear_solver.hpp"
#include "solvers/solver_options.hpp"

namespace sinter {

/// The [solver] table as an option parser sees it (io adapts its TOML section to it): typed reads
/// that record the key as known, and errors that name the file, line and key.
class SolverKeys {
 public:
  virtual ~SolverKeys() = default;
  virtual bool has(const std::string& key) const = 0;
  virtual double number(const std::string& key, double def) = 0;
  virtual long integer(const std::string& key, long def) = 0;
  virtual std::string string(const std::string& key, const std::string& def) = 0;
  virtual bool boolean(const std::string& key, bool def) = 0;
  /// A string that must be one of `allowed`.
  virtual std::string choice(const std::string& key, const std::string& def, const std::vector<std::string>& allowed) = 0;
  /// Throws InputError "file:line: key 'solver.key': msg".
  [[noreturn]] virtual void fail(const std::string& key, const std::string& msg) const = 0;
  /// A number that must be > 0 (fails "must be > 0, got v").
  double positive(const std::string& key, double def);
  /// A number that must be >= 0 (fails "must be >= 0, got v").
  double nonnegative(const std::string& key, double def);
};

/// One registered backend.
struct BackendEntry {
  const char* name;         ///< the value of solver.backend and --backend
  const char* description;  ///< one line for --help and errors
  bool distributed;         ///< can split the system over several processes (else one process only)
  /// Reads the PETSc options database (flags after "--", PETSC_OPTIONS): the program then sets
  /// PETSc up for it and reports options no solver used.
  bool reads_petsc_options;
  /// Builds the solver for opts; group has one process unless `distributed`.
  std::unique_ptr<LinearSolver> (*make)(const SolverOptions& opts, const ProcessGroup& group);
  /// Reads this backend's own keys of the [solver] table into opts. Every entry's parser runs,
  /// whatever the chosen backend, so that a case file is checked whole.
  void (*parse_options)(SolverKeys& keys, SolverOptions& opts);
  /// Expected peak resident memory of one sintering step with n particles, bytes; `model` gets the
  /// formula, for messages (fitted to bench/RESULTS.md; docs/method.md, "Memory estimate").
  double (*step_bytes)(const SolverOptions& opts, double n, std::string& model);
  /// What to suggest when a case does not fit in memory with this backend ("" for nothing).
  const char* memory_advice;
  /// Switches the reuse of an older factorization as a CG preconditioner on (lagged) or off, for
  /// a backend that factorizes; null for one that has no such reuse (opts stay as they are).
  void (*set_factor_reuse)(SolverOptions& opts, bool lagged);
};

/// Every registered backend, in the order of the table (the first is the default).
const std::vector<BackendEntry>& backend_registry();

/// The entry named `name`, or null if none is registered under it.
const BackendEntry* lookup_backend(const std::string& name);

/// The entry named `name`; throws InputError "unknown solver backend "x" (expected a, b or c)".
const BackendEntry& find_backend(const std::string& name);

/// The registered names, in table order.
std::vector<std::string> backend_names();

/// The registered names for a message: "a, b or c".
std::string backend_name_list();

/// The names of the backends that can run on several processes: "a or b".
std::string distributed_backend_list();

/// Throws InputError unless `backend` can run on `processes` processes (a serial backend on
/// several), naming the backends that can.
void verify_backend_runs_on(const std::string& backend, int processes);

/// Reads the [solver] table's backend keys into opts: backend, rtol, max_iterations and
/// blas_threads, then every entry's own keys (BackendEntry::parse_options). The table's other
/// keys (pattern_skin, ordering_skin) are the caller's; it checks for unknown keys after both.
void parse_solver_options(SolverKeys& keys, SolverOptions& opts);

/// Reuse of an older factorization as a CG preconditioner (inexact Newton of the reduction): on
/// (lagged) or off for a backend that factorizes; no change for the others.
void set_factor_reuse(SolverOptions& opts, bool lagged);

}  // namespace sinter
