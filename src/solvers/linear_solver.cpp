#include "solvers/linear_solver.hpp"

#include <dlfcn.h>

#include "core/error.hpp"
#include "solvers/cholmod_solver.hpp"
#include "solvers/eigen_cg_solver.hpp"
#include "solvers/petsc_solver.hpp"

namespace sinter {

bool set_blas_threads(int n) {
  // OpenBLAS's own entry point, looked up in the process: Debian chooses the BLAS at run time
  // (update-alternatives), so the library linked may be OpenBLAS, BLIS or the reference BLAS.
  using SetThreads = void (*)(int);
  if (auto* f = reinterpret_cast<SetThreads>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"))) {
    f(n);
    return true;
  }
  return false;
}

std::unique_ptr<LinearSolver> make_linear_solver(const SolverOptions& opts, const ProcessGroup& group) {
  // A distributed run is one process per core, and Open MPI binds each rank to its core: a BLAS
  // thread beside a rank would share that core, and OpenBLAS's idle threads spin (sched_yield) for
  // a while after every call, here after the solve's vector operations, slowing the assembly that
  // follows (bench/RESULTS.md, "Distributed runs: one BLAS thread per process"). One thread each.
  if (!group.serial()) set_blas_threads(1);
  else if (opts.blas_threads > 0) set_blas_threads(opts.blas_threads);
  if (!group.serial()) {
    SINTER_VERIFY(opts.backend == "petsc", InputError,
                  "solver.backend = \"" << opts.backend << "\" is serial: a run on " << group.size()
                                         << " processes needs backend = \"petsc\" (or --backend petsc)");
    return std::make_unique<PetscSolver>(opts, group);
  }
  if (opts.backend == "cholmod") return std::make_unique<CholmodSolver>(opts);
  if (opts.backend == "petsc") return std::make_unique<PetscSolver>(opts);
  if (opts.backend == "eigen-cg") return std::make_unique<EigenCgSolver>(opts);
  throw InputError("unknown solver backend \"" + opts.backend + "\" (expected cholmod, petsc or eigen-cg)");
}

}  // namespace sinter
