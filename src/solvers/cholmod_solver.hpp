#pragma once
/// CHOLMOD supernodal Cholesky backend; reuses the symbolic analysis while the pattern is unchanged
/// and, in "lagged" mode, reuses an older numeric factor as a CG preconditioner.
#include <memory>

#include "solvers/backend_registry.hpp"
#include "solvers/linear_solver.hpp"

namespace sinter {

/// CHOLMOD backend (see SolverOptions::lag_max_iterations for the reuse policy). It takes an
/// ordering hint (near pairs) for its node orderings.
class CholmodSolver final : public LinearSolver, public OrderingHint {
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

// Its registry row (backend_registry.cpp).
/// A CholmodSolver (one process: the group is not used).
std::unique_ptr<LinearSolver> make_cholmod_solver(const SolverOptions& opts, const ProcessGroup& group);
/// The keys cholmod_reuse, lag_max_iterations, cholmod_ordering, cholmod_reorder_growth.
void parse_cholmod_options(SolverKeys& keys, SolverOptions& opts);
/// Peak bytes of a step with n particles: a fixed part, a linear part and the nested-dissection fill.
double cholmod_step_bytes(const SolverOptions& opts, double n, std::string& model);
/// Lagged: a factor serves CG while it converges within 30 iterations; fresh: one per matrix.
void set_cholmod_factor_reuse(SolverOptions& opts, bool lagged);

}  // namespace sinter
