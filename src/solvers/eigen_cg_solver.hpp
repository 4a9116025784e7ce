#pragma once
/// Dependency-light fallback: Eigen's conjugate gradient with incomplete Cholesky or Jacobi.
#include <memory>

#include "solvers/backend_registry.hpp"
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

// Its registry row (backend_registry.cpp).
/// An EigenCgSolver (one process: the group is not used).
std::unique_ptr<LinearSolver> make_eigen_cg_solver(const SolverOptions& opts, const ProcessGroup& group);
/// The key eigen_preconditioner.
void parse_eigen_cg_options(SolverKeys& keys, SolverOptions& opts);
/// Peak bytes of a step with n particles: linear in n, as the other iterative backends.
double eigen_cg_step_bytes(const SolverOptions& opts, double n, std::string& model);

}  // namespace sinter
