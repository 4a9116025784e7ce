#include "solvers/linear_solver.hpp"

#include "core/error.hpp"
#include "solvers/cholmod_solver.hpp"
#include "solvers/eigen_cg_solver.hpp"
#include "solvers/petsc_solver.hpp"

namespace sinter {

std::unique_ptr<LinearSolver> make_linear_solver(const SolverOptions& opts) {
  if (opts.backend == "cholmod") return std::make_unique<CholmodSolver>(opts);
  if (opts.backend == "petsc") return std::make_unique<PetscSolver>(opts);
  if (opts.backend == "eigen-cg") return std::make_unique<EigenCgSolver>(opts);
  throw InputError("unknown solver backend \"" + opts.backend + "\" (expected cholmod, petsc or eigen-cg)");
}

}  // namespace sinter
