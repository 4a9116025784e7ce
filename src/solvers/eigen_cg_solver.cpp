#include "solvers/eigen_cg_solver.hpp"

#include <sstream>

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/Sparse>

#include "core/error.hpp"

namespace sinter {

struct EigenCgSolver::Impl {
  using Mat = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;
  SolverOptions opts;
  Mat A;
  Eigen::ConjugateGradient<Mat, Eigen::Lower | Eigen::Upper, Eigen::IncompleteCholesky<double>> ic;
  Eigen::ConjugateGradient<Mat, Eigen::Lower | Eigen::Upper, Eigen::DiagonalPreconditioner<double>> jac;
  bool use_ic = true;
};

EigenCgSolver::EigenCgSolver(const SolverOptions& opts) : impl_(std::make_unique<Impl>()) {
  impl_->opts = opts;
  SINTER_VERIFY(opts.eigen_preconditioner == "ic" || opts.eigen_preconditioner == "jacobi", InputError,
                "solver.eigen_preconditioner must be \"ic\" or \"jacobi\", got \"" << opts.eigen_preconditioner << "\"");
  impl_->use_ic = opts.eigen_preconditioner == "ic";
}
EigenCgSolver::~EigenCgSolver() = default;

void EigenCgSolver::set_matrix(const CsrMatrix& K) {
  // CSR of a symmetric matrix is its CSC: map it without conversion, then copy into Eigen storage.
  Eigen::Map<const Impl::Mat> view(K.n, K.n, int(K.val.size()), K.rowptr.data(), K.col.data(), K.val.data());
  impl_->A = view;
  auto setup = [&](auto& s) {
    s.setTolerance(impl_->opts.rtol);
    s.setMaxIterations(impl_->opts.max_iterations);
    s.compute(impl_->A);
    SINTER_VERIFY(s.info() == Eigen::Success, NumericalError, "Eigen CG preconditioner setup failed");
  };
  if (impl_->use_ic) setup(impl_->ic);
  else setup(impl_->jac);
}

void EigenCgSolver::set_rtol(double rtol) { impl_->opts.rtol = rtol; }

SolveReport EigenCgSolver::solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) {
  SolveReport rep;
  auto run = [&](auto& s) {
    s.setTolerance(impl_->opts.rtol);
    x = s.solveWithGuess(b, x.size() == b.size() ? x : Eigen::VectorXd::Zero(b.size()).eval());
    rep.iterations = int(s.iterations());
    rep.residual = s.error();
    if (s.info() != Eigen::Success) {
      std::ostringstream os;
      os << "Eigen CG did not reach rtol " << impl_->opts.rtol << " in " << s.iterations() << " iterations (relative residual "
         << s.error() << ", limit solver.max_iterations = " << impl_->opts.max_iterations << ")";
      throw NumericalFault(FaultKind::LinearSolve, -1, {}, -1, os.str());
    }
  };
  if (impl_->use_ic) run(impl_->ic);
  else run(impl_->jac);
  rep.factorized = true;
  return rep;
}

std::unique_ptr<LinearSolver> make_eigen_cg_solver(const SolverOptions& opts, const ProcessGroup& /*group*/) {
  return std::make_unique<EigenCgSolver>(opts);
}

void parse_eigen_cg_options(SolverKeys& keys, SolverOptions& opts) {
  opts.eigen_preconditioner = keys.choice("eigen_preconditioner", "ic", {"ic", "jacobi"});
}

double eigen_cg_step_bytes(const SolverOptions& /*opts*/, double n, std::string& model) {
  model = "Eigen CG: 35 MB + 4.1 kB N";
  return 35 * 1e6 + 4.1e3 * n;
}

}  // namespace sinter
