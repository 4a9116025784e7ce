#include "solvers/linear_solver.hpp"

#include <dlfcn.h>

#include "solvers/backend_registry.hpp"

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
  const BackendEntry& entry = find_backend(opts.backend);
  verify_backend_runs_on(opts.backend, group.size());
  // A group of one process solves as this process alone, whatever communicator it holds.
  return entry.make(opts, group.serial() ? ProcessGroup() : group);
}

}  // namespace sinter
