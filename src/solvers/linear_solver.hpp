#pragma once
/// The one narrow interface behind which the linear-solver backends live (set the matrix, solve,
/// report), and the optional capabilities a backend may offer beside it: a caller asks the solver
/// for one (LinearSolver::capability) and skips that hint when the backend does not offer it.
#include <Eigen/Core>
#include <functional>
#include <memory>
#include <string>
#include <typeinfo>
#include <utility>
#include <vector>

#include "assembly/block_system.hpp"
#include "assembly/contact_operator.hpp"
#include "solvers/solver_options.hpp"

namespace sinter {

/// What a solve did: iterations (0 for a direct solve), relative residual, whether it refactored.
struct SolveReport {
  int iterations = 0;
  double residual = 0.0;       ///< ||F - K V|| / ||F||
  bool factorized = false;     ///< a (re)factorization happened in this solve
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
  /// K.n unknowns (x then reaches every rank of a distributed solve), or, for a distributed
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
  /// The backend and its configuration, for the log ("cholmod", "petsc(cg+gamg)").
  virtual std::string name() const = 0;
  /// One line on where the solver's time went so far (for the log); empty if it keeps no account.
  virtual std::string summary() const { return {}; }

  /// The capability C (one of the interfaces below) if this backend offers it under its options,
  /// else null: `if (auto* h = solver.capability<OrderingHint>()) h->set_ordering_hint(...)`.
  template <class C>
  C* capability() {
    C* c = dynamic_cast<C*>(this);
    return c && offers(typeid(C)) ? c : nullptr;
  }
  template <class C>
  const C* capability() const {
    const C* c = dynamic_cast<const C*>(this);
    return c && offers(typeid(C)) ? c : nullptr;
  }

 protected:
  /// Whether a capability this backend implements is switched on by its options (all by default).
  virtual bool offers(const std::type_info& /*capability*/) const { return true; }
};

/// Capability: an ordering hint. The backend computes a fill-reducing ordering that should survive
/// new contacts, so it takes the node pairs (3×3 blocks) likely to be coupled soon.
class OrderingHint {
 public:
  /// Appends node pairs (a, b) to its argument; called only when an ordering is computed.
  using NodePairs = std::function<void(std::vector<std::pair<int, int>>&)>;
  /// Sets the hint for the next solves; nullptr removes it (before the state it refers to goes).
  virtual void set_ordering_hint(NodePairs pairs) = 0;

 protected:
  ~OrderingHint() = default;
};

/// Capability: node coordinates, from which the backend builds rigid-body modes (near-null space).
class CoordinateHint {
 public:
  /// Node coordinates, m, 3 per node: all nodes, or a distributed solve's own rows; used from the
  /// next set_matrix on (call it before set_matrix).
  virtual void set_coordinates(const Eigen::VectorXd& xyz) = 0;

 protected:
  ~CoordinateHint() = default;
};

/// Capability: the backend applies K from its contacts' 3×3 blocks (matrix-free) in its Krylov
/// method; the assembled K only builds the preconditioner. The caller then keeps the contacts'
/// blocks (ContactAssembler::set_record_operator) and their pinning.
class OperatorInput {
 public:
  /// K as its contacts' blocks, the same operator as the next set_matrix's K (pinning included);
  /// the caller keeps it alive and unchanged as it does K (call it before set_matrix).
  virtual void set_operator(const ContactOperator* op) = 0;

 protected:
  ~OperatorInput() = default;
};

/// Capability: the backend takes K as a preconditioning matrix from which one border unknown's
/// couplings are left out (its Krylov method applies the operator, OperatorInput), and corrects its
/// preconditioner for that low-rank difference.
class BorderCorrection {
 public:
  /// The global unknown whose couplings K leaves out while the operator keeps them (the top plate's
  /// vertical velocity, ContactAssembler::set_decouple_plate), or −1 for none.
  virtual void set_border_dof(int dof) = 0;

 protected:
  ~BorderCorrection() = default;
};

/// Capability: the backend reuses work across matrices only while the sparsity pattern stays, so it
/// asks for a pattern with a skin of near pairs when the case gives none.
class PatternPreference {
 public:
  /// The sparsity-pattern skin, × mean radius.
  virtual double preferred_pattern_skin() const = 0;

 protected:
  ~PatternPreference() = default;
};

/// Creates the backend named in opts (backend_registry.hpp); throws InputError for an unknown
/// name, or for a backend that cannot split the system over a group of several processes.
std::unique_ptr<LinearSolver> make_linear_solver(const SolverOptions& opts, const ProcessGroup& group = ProcessGroup());

}  // namespace sinter
