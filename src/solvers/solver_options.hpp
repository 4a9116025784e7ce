#pragma once
/// Settings of the linear solve, as the case file's [solver] table gives them: plain data, no
/// algorithm. The backends that read each field are named in its comment; the names a case may
/// give in `backend` are the rows of solvers/backend_registry.cpp.
#include <string>

namespace sinter {

/// Options of the linear solve (the case file's [solver] table; docs/case-file.md).
struct SolverOptions {
  // Every backend.
  std::string backend = "cholmod";  ///< a registered backend's name (the registry's first row is the default)
  double rtol = 1e-10;              ///< relative residual target of iterative solves
  int max_iterations = 2000;        ///< iteration cap of iterative solves
  /// Threads of the BLAS (OpenBLAS) of a serial run: inside CHOLMOD's supernodal factorization,
  /// and in PETSc's vector operations (dot products, norms and updates of long vectors). The
  /// threaded BLAS sums in an order set by its thread count, so this is a numerical setting: a
  /// fixed count makes a run bit-identical whatever OPENBLAS_NUM_THREADS or the machine's core
  /// count say. 0 = leave the BLAS as the environment sets it (results then depend on it at
  /// round-off). A distributed run always uses 1 (make_linear_solver).
  int blas_threads = 2;

  // CHOLMOD.
  /// Reuse a factorization as CG preconditioner for later matrices ("lagged"), refactoring when CG
  /// needs more than this many iterations; 0 = factorize every matrix ("fresh").
  int lag_max_iterations = 0;
  /// Fill-reducing ordering: node-metis (METIS on the particle graph, reused while the factor
  /// grows by less than cholmod_reorder_growth) | node-amd | metis | nesdis | amd (on the scalar matrix).
  std::string cholmod_ordering = "node-metis";
  double cholmod_reorder_growth = 0.05;  ///< relative factor growth that triggers a new node ordering
  /// Factor K without its off-diagonal 3×3 blocks that are exactly zero (pattern entries kept for
  /// contacts that may form, bonds that broke): the same factor with less fill, at the price of a
  /// symbolic analysis whenever the set of nonzero blocks changed. Used by reduction.
  bool cholmod_drop_zero_blocks = false;

  // PETSc.
  std::string petsc_options;  ///< PETSc options database string from the case file
  /// Near-null space handed to the preconditioner (GAMG): "rigid" (3 translations and 3 rotations
  /// per aggregate, from the node coordinates) or "translations" (block size 3 alone).
  std::string near_null_space = "translations";
  /// Keep the preconditioner built for an earlier matrix while that pays ("lagged"), or build it
  /// for every matrix ("fresh"). The rule counts iterations only (deterministic).
  bool petsc_lagged = true;
  /// Lagged: the cost of one preconditioner setup in CG iterations (measured for GAMG).
  double pc_setup_iterations = 50.0;
  /// Apply K in the Krylov method and in the finest level's smoother from the contacts' 3×3 blocks
  /// (ContactOperator) instead of the assembled matrix, which the preconditioner is still built
  /// from: the same K to round-off, with less memory traffic per product (bench/RESULTS.md). On
  /// several processes each rank applies its rows, with the other ends of its contacts scattered
  /// from their owners.
  bool matrix_free = true;
  /// With matrix_free (an iterative solve): build the preconditioner from K without the top
  /// plate's couplings to its particles, and correct it for them by a rank-one term for the plate
  /// mode (BorderCorrection). false: the couplings stay in K. Fewer CG iterations and no dense
  /// block in GAMG's first coarse level (bench/RESULTS.md).
  bool petsc_split_plate = true;

  // Eigen CG.
  std::string eigen_preconditioner = "ic";  ///< ic | jacobi
};

}  // namespace sinter
