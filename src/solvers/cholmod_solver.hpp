#pragma once
/// CHOLMOD supernodal Cholesky backend; reuses the symbolic analysis while the pattern is unchanged
/// and, in "lagged" mode, reuses an older numeric factor as a CG preconditioner.
#include <memory>

#include "solvers/linear_solver.hpp"

namespace sinter {

/// CHOLMOD backend (see SolverOptions::lag_max_iterations for the reuse policy).
class CholmodSolver final : public LinearSolver {
 public:
  explicit CholmodSolver(const SolverOptions& opts);
  ~CholmodSolver() override;
  void set_matrix(const CsrMatrix& K) override;
  SolveReport solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) override;
  void invalidate() override;
  std::string name() const override { return "cholmod"; }
  /// Number of numeric factorizations and symbolic analyses done so far.
  long factorizations() const;
  long analyses() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sinter
