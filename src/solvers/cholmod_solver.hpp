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
  void set_rtol(double rtol) override;
  void set_ordering_hint(NodePairs pairs) override;
  std::string name() const override { return "cholmod"; }
  std::string summary() const override;
  /// Number of numeric factorizations and symbolic analyses done so far.
  long factorizations() const;
  long analyses() const;
  /// Where the time went so far (wall seconds) and the size of the current factor (benchmarks).
  struct Timings {
    double analyse = 0.0, factorize = 0.0, apply = 0.0;  ///< s: symbolic analyses, numeric factorizations, L Lᵀ solves
    long applications = 0;                               ///< factor applications (solves with L Lᵀ)
    long orderings = 0;                                  ///< node orderings computed (node-metis)
    double factor_nonzeros = 0.0, factor_flops = 0.0;    ///< of the current factor (CHOLMOD's lnz and fl)
  };
  Timings timings() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sinter
