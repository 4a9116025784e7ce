#pragma once
/// Dependency-light fallback: Eigen's conjugate gradient with incomplete Cholesky or Jacobi.
#include <memory>

#include "solvers/linear_solver.hpp"

namespace sinter {

/// Eigen CG backend.
class EigenCgSolver final : public LinearSolver {
 public:
  explicit EigenCgSolver(const SolverOptions& opts);
  ~EigenCgSolver() override;
  void set_matrix(const CsrMatrix& K) override;
  SolveReport solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) override;
  void set_rtol(double rtol) override;
  std::string name() const override { return "eigen-cg"; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sinter
