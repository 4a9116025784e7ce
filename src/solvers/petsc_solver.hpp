#pragma once
/// PETSc KSP backend: defaults (CG + GAMG, block size 3, translations or rigid-body modes as the
/// near-null space, the preconditioner lagged across matrices while that pays) are set first,
/// then the case file's options, then PETSC_OPTIONS and the command line override them.
#include <memory>
#include <string>
#include <typeinfo>
#include <vector>

#include "solvers/backend_registry.hpp"
#include "solvers/linear_solver.hpp"
#include "solvers/petsc_environment.hpp"

namespace sinter {

/// PETSc KSP backend. On a process group of several ranks (a distributed run) it solves with a
/// parallel matrix (MPIAIJ, block size 3) made of the rows each rank holds (CsrMatrix::row0,
/// rows()); b and x stay whole on every rank: each rank hands in its rows of b and gets all of x.
/// Capabilities: node coordinates (rigid-body modes), with SolverOptions::matrix_free the operator
/// from the contacts' blocks (the Krylov method and the finest smoother apply it, the
/// preconditioner is built from K) and then the border correction, and a pattern skin when lagged.
class PetscSolver final : public LinearSolver,
                          public CoordinateHint,
                          public OperatorInput,
                          public BorderCorrection,
                          public PatternPreference {
 public:
  explicit PetscSolver(const SolverOptions& opts, const ProcessGroup& group = ProcessGroup());
  ~PetscSolver() override;
  void set_matrix(const CsrMatrix& K) override;
  SolveReport solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) override;
  void set_coordinates(const Eigen::VectorXd& xyz) override;
  /// True with SolverOptions::matrix_free (the OperatorInput capability is offered).
  bool uses_operator() const;
  void set_operator(const ContactOperator* op) override;
  /// With the operator: wraps the configured preconditioner M (built from K) in a shell that adds
  /// a rank-one term for the border unknown (its Schur complement), whose couplings the operator
  /// has and K lacks.
  void set_border_dof(int dof) override;
  /// True with the operator, SolverOptions::petsc_split_plate and an iterative method (not
  /// preonly): the BorderCorrection capability is offered.
  bool corrects_border() const;
  /// Products with the matrix-free operator so far (0 unless uses_operator()).
  long operator_products() const;
  /// Sets the KSP rtol, unless -ksp_rtol is in the options database (the user's flag wins).
  void set_rtol(double rtol) override;
  std::string name() const override;
  /// The next solve builds a fresh preconditioner.
  void invalidate() override;
  void release() override;
  std::string summary() const override;
  /// 0.1 with the lagged preconditioner (a new pattern forces a new setup), else 0.
  double preferred_pattern_skin() const override;
  /// Preconditioner setups so far, and solves that used an older preconditioner.
  long setups() const;
  long reused_solves() const;


 protected:
  bool offers(const std::type_info& capability) const override;

 private:
  struct Impl;  // PETSc's objects (petsc_solver_impl.hpp)
  std::unique_ptr<Impl> impl_;
};

// Its registry row (backend_registry.cpp).
/// A PetscSolver on group.
std::unique_ptr<LinearSolver> make_petsc_solver(const SolverOptions& opts, const ProcessGroup& group);
/// The keys petsc_options (checked to be "-name [value]" tokens), petsc_reuse,
/// pc_setup_iterations, near_null_space, matrix_free, petsc_split_plate.
void parse_petsc_options(SolverKeys& keys, SolverOptions& opts);
/// Peak bytes of a step with n particles: linear in n, more with BoomerAMG (hypre) than with GAMG.
double petsc_step_bytes(const SolverOptions& opts, double n, std::string& model);

}  // namespace sinter
