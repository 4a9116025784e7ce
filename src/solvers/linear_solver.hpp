#pragma once
/// The one narrow interface behind which the linear-solver backends live.
#include <Eigen/Core>
#include <memory>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "assembly/block_system.hpp"
#include "assembly/contact_operator.hpp"

namespace sinter {

/// What a solve did: iterations (0 for a direct solve), relative residual, whether it refactored.
struct SolveReport {
  int iterations = 0;
  double residual = 0.0;       ///< ||F - K V|| / ||F||
  bool factorized = false;     ///< a (re)factorization happened in this solve
};

/// Options shared by the backends (from the case file's [solver] table).
struct SolverOptions {
  std::string backend = "cholmod";  ///< cholmod | petsc | eigen-cg
  double rtol = 1e-10;              ///< relative residual target of iterative solves
  int max_iterations = 2000;
  /// CHOLMOD: reuse a factorization as CG preconditioner for later matrices ("lagged"), refactoring
  /// when CG needs more than this many iterations; 0 = factorize every matrix ("fresh").
  int lag_max_iterations = 0;
  /// CHOLMOD fill-reducing ordering: node-metis (METIS on the particle graph, reused while the
  /// factor grows by less than cholmod_reorder_growth) | metis | nesdis | amd (on the scalar matrix).
  std::string cholmod_ordering = "node-metis";
  double cholmod_reorder_growth = 0.05;
  /// CHOLMOD: factor K without its off-diagonal 3×3 blocks that are exactly zero (pattern entries
  /// kept for contacts that may form, bonds that broke): the same factor with less fill, at the
  /// price of a symbolic analysis whenever the set of nonzero blocks changed. Used by reduction.
  bool cholmod_drop_zero_blocks = false;
  std::string petsc_options;        ///< PETSc options database string from the case file
  /// PETSc: near-null space handed to the preconditioner (GAMG): "rigid" (3 translations and 3
  /// rotations per aggregate, from the node coordinates) or "translations" (block size 3 alone).
  std::string near_null_space = "translations";
  /// PETSc: keep the preconditioner built for an earlier matrix while that pays ("lagged"), or
  /// build it for every matrix ("fresh"). The rule counts iterations only (deterministic).
  bool petsc_lagged = true;
  /// PETSc lagged: the cost of one preconditioner setup in CG iterations (measured for GAMG).
  double pc_setup_iterations = 50.0;
  std::string eigen_preconditioner = "ic";  ///< ic | jacobi
  /// Threads of the BLAS (OpenBLAS) of a serial run: inside CHOLMOD's supernodal factorization,
  /// and in PETSc's vector operations (dot products, norms and updates of long vectors). The
  /// threaded BLAS sums in an order set by its thread count, so this is a numerical setting: a
  /// fixed count makes a run bit-identical whatever OPENBLAS_NUM_THREADS or the machine's core
  /// count say. 0 = leave the BLAS as the environment sets it (results then depend on it at
  /// round-off). A distributed run always uses 1 (make_linear_solver).
  int blas_threads = 2;
  /// PETSc: apply K in the Krylov method and in the finest level's smoother from the
  /// contacts' 3×3 blocks (ContactOperator) instead of the assembled matrix, which the
  /// preconditioner is still built from. The same K to round-off, with less memory traffic per
  /// product (cases/nio-ysz: 26.6 against 40.9 s, bench/RESULTS.md). On several processes each
  /// rank applies its rows, with the other ends of its contacts scattered from their owners.
  bool matrix_free = true;
  /// PETSc with matrix_free (an iterative solve): build the preconditioner from K without the top
  /// plate's couplings to its particles, and correct it for them by a rank-one term for the plate
  /// mode (set_border_dof). false: the couplings stay in K. 300,000 particles: 163 against 177 CG
  /// iterations in 4 steps, and no dense block in GAMG's first coarse level (bench/RESULTS.md).
  bool petsc_split_plate = true;
};

/// Sets the BLAS thread count (OpenBLAS, found at run time; a BLAS without threads is left alone).
/// Returns false if the loaded BLAS offers no way to set it.
bool set_blas_threads(int n);

/// A symmetric positive definite solver: set the matrix, then solve any number of right-hand sides.
class LinearSolver {
 public:
  virtual ~LinearSolver() = default;
  /// Takes the matrix; the solver may keep a reference, or (PETSc) use its arrays in place, until the
  /// next call: the caller keeps K alive and changes it only before calling set_matrix again.
  virtual void set_matrix(const CsrMatrix& K) = 0;
  /// Solves K x = b; x holds the initial guess on entry for iterative methods. b and x hold all
  /// K.n unknowns (x then reaches every rank of a distributed solve), or, for a distributed PETSc
  /// solve, only the rows of K this rank holds (x stays on it).
  virtual SolveReport solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) = 0;
  /// Relative residual target of the next solves (iterative backends and lagged CHOLMOD; a direct
  /// solve is exact anyway). Replaces SolverOptions::rtol until called again.
  virtual void set_rtol(double rtol) = 0;
  /// Forget any reused factorization/preconditioner (next solve starts fresh).
  virtual void invalidate() {}
  /// Frees what was built for the current matrix (preconditioner, a view of K's arrays) before a new
  /// sparsity pattern replaces K, so that old and new never coexist; set_matrix must follow before the
  /// next solve. Backends that keep nothing of K's pattern, or reuse it, may ignore it.
  virtual void release() {}
  /// Ordering hint: a function that appends node pairs (3×3 blocks) likely to be coupled soon, so a
  /// fill-reducing ordering computed with them survives new contacts. Called only when needed.
  using NodePairs = std::function<void(std::vector<std::pair<int, int>>&)>;
  virtual void set_ordering_hint(NodePairs /*pairs*/) {}
  /// Near-null-space hint: node coordinates (3 per node: all nodes, or a distributed solve's own
  /// rows) for rigid-body modes; used from the next set_matrix on (call it before set_matrix).
  virtual void set_coordinates(const Eigen::VectorXd& /*xyz*/) {}
  /// Whether this backend applies K from its contacts' blocks (see set_operator).
  virtual bool uses_operator() const { return false; }
  /// K as its contacts' blocks, the same operator as the next set_matrix's K (pinning included),
  /// for a backend that uses_operator(); the caller keeps it alive and unchanged as it does K.
  virtual void set_operator(const ContactOperator* /*op*/) {}
  /// The global unknown whose couplings to the others the matrix K leaves out while the operator
  /// keeps them (the top plate's vertical velocity, ContactAssembler::set_decouple_plate), or −1:
  /// the solver then corrects its preconditioner built from K for that low-rank difference.
  virtual void set_border_dof(int /*dof*/) {}
  /// True if the solver takes K as a preconditioning matrix from which a border unknown's
  /// couplings may be left out (its Krylov method applies the operator, set_operator).
  virtual bool corrects_border() const { return false; }
  virtual std::string name() const = 0;
  /// The sparsity-pattern skin (× mean radius) this backend wants when the case gives none: a
  /// backend that reuses work across matrices only while the pattern stays asks for one.
  virtual double preferred_pattern_skin() const { return 0.0; }
  /// One line on where the solver's time went so far (for the log); empty if it keeps no account.
  virtual std::string summary() const { return {}; }
};

/// Creates the backend named in opts; throws InputError for an unknown name. On a group of several
/// processes only "petsc" can split the system over them (InputError for the others).
std::unique_ptr<LinearSolver> make_linear_solver(const SolverOptions& opts, const ProcessGroup& group = ProcessGroup());

}  // namespace sinter
