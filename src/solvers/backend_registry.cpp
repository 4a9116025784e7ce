#include "solvers/backend_registry.hpp"
#include "core/number_text.hpp"

#include <sstream>

#include "core/error.hpp"
#include "solvers/cholmod_solver.hpp"
#include "solvers/eigen_cg_solver.hpp"
#include "solvers/petsc_solver.hpp"

namespace sinter {

namespace {

/// Joins names as "a, b or c" (quoted: "\"a\" or \"b\"").
std::string join(const std::vector<std::string>& names, bool quoted = false) {
  std::string s;
  for (std::size_t k = 0; k < names.size(); ++k) {
    if (k > 0) s += k + 1 == names.size() ? " or " : ", ";
    s += quoted ? "\"" + names[k] + "\"" : names[k];
  }
  return s;
}

std::vector<std::string> distributed_names() {
  std::vector<std::string> v;
  for (const BackendEntry& e : backend_registry())
    if (e.distributed) v.emplace_back(e.name);
  return v;
}
}  // namespace

double SolverKeys::positive(const std::string& key, double def) {
  const double v = number(key, def);
  if (!(v > 0)) fail(key, "must be > 0, got " + number_text(v));
  return v;
}

double SolverKeys::nonnegative(const std::string& key, double def) {
  const double v = number(key, def);
  if (v < 0) fail(key, "must be >= 0, got " + number_text(v));
  return v;
}

const std::vector<BackendEntry>& backend_registry() {
  // One row per backend (a new backend: its file, one row here, its test in test_backends.cpp).
  static const std::vector<BackendEntry> table = {
      {"cholmod", "CHOLMOD supernodal Cholesky, a direct solve (one process)", false, false, make_cholmod_solver,
       parse_cholmod_options, cholmod_step_bytes, "use an iterative backend (solver.backend = \"petsc\"), ",
       set_cholmod_factor_reuse},
      {"petsc", "PETSc KSP, CG + GAMG unless PETSc options say otherwise (one or several processes)", true, true,
       make_petsc_solver, parse_petsc_options, petsc_step_bytes, "", nullptr},
      {"eigen-cg", "Eigen's conjugate gradients with incomplete Cholesky or Jacobi (one process)", false, false,
       make_eigen_cg_solver, parse_eigen_cg_options, eigen_cg_step_bytes, "", nullptr},
  };
  return table;
}

const BackendEntry* lookup_backend(const std::string& name) {
  for (const BackendEntry& e : backend_registry())
    if (name == e.name) return &e;
  return nullptr;
}

const BackendEntry& find_backend(const std::string& name) {
  const BackendEntry* e = lookup_backend(name);
  SINTER_VERIFY(e, InputError, "unknown solver backend \"" << name << "\" (expected " << backend_name_list() << ")");
  return *e;
}

std::vector<std::string> backend_names() {
  std::vector<std::string> v;
  for (const BackendEntry& e : backend_registry()) v.emplace_back(e.name);
  return v;
}

std::string backend_name_list() { return join(backend_names()); }

std::string distributed_backend_list() { return join(distributed_names()); }

void verify_backend_runs_on(const std::string& backend, int processes) {
  if (processes <= 1 || find_backend(backend).distributed) return;
  const std::vector<std::string> d = distributed_names();
  throw InputError("solver.backend = \"" + backend + "\" runs on one process; a run on " + std::to_string(processes) +
                   " processes (mpirun) needs --backend " + join(d) + " or [solver] backend = " + join(d, true));
}

void parse_solver_options(SolverKeys& keys, SolverOptions& opts) {
  opts.backend = keys.choice("backend", backend_registry().front().name, backend_names());
  opts.rtol = keys.positive("rtol", opts.rtol);
  if (opts.rtol >= 1e-2) keys.fail("rtol", "must be < 1e-2");
  opts.max_iterations = int(keys.integer("max_iterations", opts.max_iterations));
  if (opts.max_iterations < 1) keys.fail("max_iterations", "must be >= 1");
  for (const BackendEntry& e : backend_registry()) e.parse_options(keys, opts);
  opts.blas_threads = int(keys.integer("blas_threads", opts.blas_threads));
  if (opts.blas_threads < 0 || opts.blas_threads > 256) keys.fail("blas_threads", "must be in 0 … 256");
}

void set_factor_reuse(SolverOptions& opts, bool lagged) {
  if (const BackendEntry* e = lookup_backend(opts.backend); e && e->set_factor_reuse) e->set_factor_reuse(opts, lagged);
}

}  // namespace sinter
