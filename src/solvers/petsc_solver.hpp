#pragma once
/// PETSc KSP backend: defaults (CG + GAMG, block size 3, translations or rigid-body modes as the
/// near-null space, the preconditioner lagged across matrices while that pays) are set first,
/// then the case file's options, then PETSC_OPTIONS and the command line override them.
#include <cctype>
#include <memory>
#include <string>
#include <vector>

#include "solvers/linear_solver.hpp"

namespace sinter {

/// Owns PetscInitialize/PetscFinalize for the program; args are PETSc options ("-ksp_type", "cg", ...).
class PetscEnvironment {
 public:
  explicit PetscEnvironment(const std::vector<std::string>& args);
  ~PetscEnvironment();
  PetscEnvironment(const PetscEnvironment&) = delete;
  PetscEnvironment& operator=(const PetscEnvironment&) = delete;
};

/// True if a token of an option string names an option ("-" followed by a letter; "-1" is a value).
inline bool is_petsc_option_token(const std::string& t) {
  return t.size() > 1 && t[0] == '-' && std::isalpha(static_cast<unsigned char>(t[1]));
}

/// Inserts the options of a case-file string that are not already set (command line and env win).
/// Throws InputError if the string is not a sequence of "-name [value]".
void insert_default_petsc_options(const std::string& options);

/// Lists options in the PETSc database that no object has used (typos, options of another solver).
std::vector<std::string> unused_petsc_options();

/// PETSc KSP backend. On a process group of several ranks (a distributed run) it solves with a
/// parallel matrix (MPIAIJ, block size 3) made of the rows each rank holds (CsrMatrix::row0,
/// rows()); b and x stay whole on every rank: each rank hands in its rows of b and gets all of x.
/// With SolverOptions::matrix_free and an operator given (set_operator), the Krylov method and the
/// finest smoother apply K from the contacts' blocks, and the preconditioner is built from K.
class PetscSolver final : public LinearSolver {
 public:
  explicit PetscSolver(const SolverOptions& opts, const ProcessGroup& group = ProcessGroup());
  ~PetscSolver() override;
  void set_matrix(const CsrMatrix& K) override;
  SolveReport solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) override;
  void set_coordinates(const Eigen::VectorXd& xyz) override;
  /// True with SolverOptions::matrix_free.
  bool uses_operator() const override;
  void set_operator(const ContactOperator* op) override;
  /// With the operator: wraps the configured preconditioner M (built from K) in a shell that adds
  /// a rank-one term for the border unknown (its Schur complement), whose couplings the operator
  /// has and K lacks.
  void set_border_dof(int dof) override;
  /// True with the operator, SolverOptions::petsc_split_plate and an iterative method (not preonly).
  bool corrects_border() const override;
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

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sinter
