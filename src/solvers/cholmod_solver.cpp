#include "solvers/cholmod_solver.hpp"

#include <cholmod.h>

#include <cstring>

#include "core/error.hpp"
#include "solvers/pcg.hpp"

namespace sinter {

struct CholmodSolver::Impl {
  SolverOptions opts;
  cholmod_common common;
  cholmod_factor* L = nullptr;
  const CsrMatrix* K = nullptr;
  std::uint64_t analysed_pattern = 0;  // pattern version of the symbolic analysis in L
  const CsrMatrix* analysed_for = nullptr;
  long n_factor = 0, n_analyse = 0;
  // Reuse policy state (deterministic, so a resumed run makes the same choices): cost of the current
  // factor in preconditioner applications, applications spent with it, solves done with it.
  double factor_cost = 0.0, applications = 0.0;
  int solves_with_factor = 0;
  bool refactor_next = false;
  cholmod_dense* Y = nullptr;  // workspaces of cholmod_solve2
  cholmod_dense* E = nullptr;
  cholmod_dense* X = nullptr;
  cholmod_dense* B = nullptr;

  Impl() {
    cholmod_start(&common);
    common.supernodal = CHOLMOD_SUPERNODAL;
    // Nested dissection (METIS) gives ~25 % less fill than AMD on sintered pillars (bench/README).
    common.nmethods = 1;
    common.method[0].ordering = CHOLMOD_METIS;
    common.print = 0;
  }
  ~Impl() {
    if (L) cholmod_free_factor(&L, &common);
    for (cholmod_dense** d : {&Y, &E, &X, &B})
      if (*d) cholmod_free_dense(d, &common);
    cholmod_finish(&common);
  }
  cholmod_sparse view(const CsrMatrix& m) {
    cholmod_sparse A;
    std::memset(&A, 0, sizeof(A));
    A.nrow = A.ncol = std::size_t(m.n);
    A.nzmax = m.val.size();
    A.p = const_cast<int*>(m.rowptr.data());
    A.i = const_cast<int*>(m.col.data());
    A.x = const_cast<double*>(m.val.data());
    A.stype = 1;  // symmetric, upper part used (CSR of a symmetric matrix = its CSC)
    A.itype = CHOLMOD_INT;
    A.xtype = CHOLMOD_REAL;
    A.dtype = CHOLMOD_DOUBLE;
    A.sorted = 1;
    A.packed = 1;
    return A;
  }
  void factorize() {
    cholmod_sparse A = view(*K);
    if (!L || analysed_pattern != K->pattern_version || analysed_for != K) {
      if (L) cholmod_free_factor(&L, &common);
      L = cholmod_analyze(&A, &common);
      SINTER_VERIFY(L && common.status >= CHOLMOD_OK, NumericalError,
                    "CHOLMOD analysis failed (status " << common.status << ")");
      analysed_pattern = K->pattern_version;
      analysed_for = K;
      ++n_analyse;
    }
    cholmod_factorize(&A, L, &common);
    SINTER_VERIFY(common.status == CHOLMOD_OK, NumericalError,
                  "CHOLMOD factorization failed: matrix not positive definite (status "
                      << common.status << ", column " << L->minor << ")");
    ++n_factor;
    // A factorization costs fl flops at roughly twice the rate of a solve's 4·lnz flops.
    factor_cost = common.lnz > 0 ? 0.5 * common.fl / (4.0 * common.lnz) : 50.0;
    applications = 0.0;
    solves_with_factor = 0;
    refactor_next = false;
  }
  void apply(const Eigen::VectorXd& r, Eigen::VectorXd& z) {
    const std::size_t n = std::size_t(r.size());
    if (!B) B = cholmod_allocate_dense(n, 1, n, CHOLMOD_REAL, &common);
    std::memcpy(B->x, r.data(), n * sizeof(double));
    cholmod_solve2(CHOLMOD_A, L, B, nullptr, &X, nullptr, &Y, &E, &common);
    z.resize(long(n));
    std::memcpy(z.data(), X->x, n * sizeof(double));
  }
};

CholmodSolver::CholmodSolver(const SolverOptions& opts) : impl_(std::make_unique<Impl>()) { impl_->opts = opts; }
CholmodSolver::~CholmodSolver() = default;

void CholmodSolver::set_matrix(const CsrMatrix& K) {
  if (impl_->K && impl_->K->n != K.n) invalidate();
  impl_->K = &K;
}

void CholmodSolver::invalidate() {
  if (impl_->L) cholmod_free_factor(&impl_->L, &impl_->common);
  impl_->refactor_next = false;
  for (cholmod_dense** d : {&impl_->B, &impl_->X})
    if (*d) cholmod_free_dense(d, &impl_->common);
}

SolveReport CholmodSolver::solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) {
  Impl& m = *impl_;
  SolveReport rep;
  auto pre = [&](const Eigen::VectorXd& r, Eigen::VectorXd& z) { m.apply(r, z); };
  const int lag = m.opts.lag_max_iterations;
  if (m.L && lag > 0 && !m.refactor_next) {  // lagged: an older factor preconditions CG on the new matrix
    PcgResult r = pcg(*m.K, b, x, pre, m.opts.rtol, lag);
    rep.iterations = r.iterations;
    rep.residual = r.residual;
    m.applications += r.iterations + 1;
    ++m.solves_with_factor;
    // Renewal rule: refactor once the last solve cost more than the running average cost per solve
    // of this factor (factorization included), i.e. when keeping it no longer pays.
    if (r.iterations + 1 > (m.factor_cost + m.applications) / m.solves_with_factor) m.refactor_next = true;
    if (r.converged) return rep;
  }
  m.factorize();
  rep.factorized = true;
  // CG with the fresh factor from the current iterate (a direct solve when starting from zero).
  PcgResult r = pcg(*m.K, b, x, pre, m.opts.rtol, 50);
  rep.iterations += r.iterations;
  rep.residual = r.residual;
  m.applications += r.iterations + 1;
  ++m.solves_with_factor;
  SINTER_VERIFY(r.converged, NumericalError,
                "CHOLMOD solve did not reach rtol " << m.opts.rtol << " (residual " << r.residual << ")");
  return rep;
}

long CholmodSolver::factorizations() const { return impl_->n_factor; }
long CholmodSolver::analyses() const { return impl_->n_analyse; }

}  // namespace sinter
