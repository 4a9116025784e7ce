#include "solvers/cholmod_solver.hpp"

#include <sstream>

#include <cholmod.h>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <cstdio>

#include "core/error.hpp"
#include "solvers/pcg.hpp"

namespace sinter {

struct CholmodSolver::Impl {
  SolverOptions opts;
  cholmod_common common;
  cholmod_factor* L = nullptr;
  const CsrMatrix* K = nullptr;
  int n_matrix = -1;  // dimension of the last matrix set (K itself may be gone by the next set_matrix)
  std::uint64_t analysed_pattern = 0;  // pattern version of the symbolic analysis in L
  const CsrMatrix* analysed_for = nullptr;
  long n_factor = 0, n_analyse = 0;
  CholmodSolver::Timings times;
  // Reuse policy state (deterministic, so a resumed run makes the same choices): cost of the current
  // factor in preconditioner applications, applications spent with it, solves done with it.
  double factor_cost = 0.0, applications = 0.0;
  int solves_with_factor = 0;
  bool refactor_next = false;
  int skip_lag = 0, lag_backoff = 0;  // solves left that factorize without trying the old factor; its next value
  cholmod_dense* Y = nullptr;  // workspaces of cholmod_solve2
  cholmod_dense* E = nullptr;
  cholmod_dense* X = nullptr;
  cholmod_dense* B = nullptr;

  // Node ordering: the fill-reducing permutation of the particle graph (expanded to the 3 unknowns of
  // each node), kept while the pattern only grows a little; the factor size when it was computed.
  std::vector<int> perm;
  double lnz_at_order = 0.0;
  OrderingHint::NodePairs hint;               // extra node pairs for the ordering (near contacts)
  std::vector<std::pair<int, int>> edges;     // workspace of order_nodes
  double nnz_at_order = 0.0;                  // entries of the matrix the ordering was computed for
  // opts.cholmod_drop_zero_blocks: the matrix that is factored (K without its zero off-diagonal
  // blocks) and workspaces of compress().
  CsrMatrix Kc;
  std::vector<int> kc_rowptr, kc_col;
  std::vector<char> keep;

  explicit Impl(const SolverOptions& o) : opts(o) {
    // Debian's CHOLMOD runs its OpenMP loops with a fixed team of 4 threads whose idle spinning
    // competes with OpenBLAS's threads: serialized, the factorization no longer competes with them
    // (docs/method.md). BLAS threads are left as
    // they are. (omp_set_num_threads does not reach a num_threads clause; this does.)
    omp_set_max_active_levels(0);
    cholmod_start(&common);
    common.supernodal = CHOLMOD_SUPERNODAL;
    common.nmethods = 1;
    // Scalar orderings (the node orderings override this per analysis): bench/README.md compares them.
    const std::string& ord = opts.cholmod_ordering;
    common.method[0].ordering = ord == "amd" ? CHOLMOD_AMD : ord == "nesdis" ? CHOLMOD_NESDIS : CHOLMOD_METIS;
    common.print = 0;
    // Supernode amalgamation: CHOLMOD merges supernodes of up to nrelax[0..2] columns when the merged
    // one has few explicit zeros (zrelax). K's unknowns come in 3×3 node blocks, and its factor's
    // small supernodes run the BLAS far below its peak: 4× CHOLMOD's defaults (4, 16, 48) factorize
    // faster for a little more memory and slightly slower factor applications; larger values gained
    // nothing and used more memory (docs/method.md).
    common.nrelax[0] = 16;
    common.nrelax[1] = 64;
    common.nrelax[2] = 192;
  }
  bool node_ordering() const { return opts.cholmod_ordering.rfind("node-", 0) == 0; }
  /// METIS (or AMD) on the node graph of K (3×3 blocks) plus the hint's pairs, expanded to scalar
  /// unknowns, into perm.
  void order_nodes(const CsrMatrix& m) {
    const int nn = m.n / 3;
    // Node pairs (b <= a) of K's blocks and of the hint, sorted by column a, without duplicates.
    edges.clear();
    for (int a = 0; a < nn; ++a)
      for (int k = m.rowptr[3 * a]; k < m.rowptr[3 * a + 1]; k += 3)
        if (m.col[k] / 3 <= a) edges.emplace_back(a, m.col[k] / 3);
    if (hint) {
      const std::size_t k0 = edges.size();
      hint(edges);
      for (std::size_t k = k0; k < edges.size(); ++k)
        if (edges[k].second > edges[k].first) std::swap(edges[k].first, edges[k].second);
      std::sort(edges.begin(), edges.end());
      edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
    }
    cholmod_sparse* G = cholmod_allocate_sparse(std::size_t(nn), std::size_t(nn), edges.size(), 1, 1, 1,
                                                CHOLMOD_PATTERN, &common);
    SINTER_VERIFY(G, NumericalError, "CHOLMOD: out of memory for the node graph");
    int* gp = static_cast<int*>(G->p);
    int* gi = static_cast<int*>(G->i);
    std::size_t w = 0;
    for (int a = 0; a < nn; ++a) {  // column a holds the neighbours b <= a (upper part, stype = 1)
      gp[a] = int(w);
      while (w < edges.size() && edges[w].first == a) gi[w] = edges[w].second, ++w;
    }
    gp[nn] = int(w);
    std::vector<int> pn(static_cast<std::size_t>(nn));
    const int ok = opts.cholmod_ordering == "node-amd" ? cholmod_amd(G, nullptr, 0, pn.data(), &common)
                                                       : cholmod_metis(G, nullptr, 0, 1, pn.data(), &common);
    cholmod_free_sparse(&G, &common);
    SINTER_VERIFY(ok, NumericalError, "CHOLMOD: ordering of the node graph failed (status " << common.status << ")");
    perm.resize(std::size_t(m.n));
    for (int a = 0; a < nn; ++a)
      for (int r = 0; r < 3; ++r) perm[std::size_t(3 * a + r)] = 3 * pn[std::size_t(a)] + r;
    ++times.orderings;
  }
  /// Symbolic analysis of m (viewed as A); with the node ordering, an older permutation is reused
  /// until the factor has grown by more than opts.cholmod_reorder_growth since that permutation was
  /// computed, or the matrix has lost more than a tenth of its entries (bonds that broke).
  cholmod_factor* analyse(const CsrMatrix& m, cholmod_sparse& A) {
    if (!node_ordering()) return cholmod_analyze(&A, &common);
    const double nnz = double(m.rowptr[std::size_t(m.n)]);
    bool ordered = perm.size() != A.nrow || nnz < 0.9 * nnz_at_order;
    if (ordered) order_nodes(m);
    common.method[0].ordering = CHOLMOD_GIVEN;
    cholmod_factor* f = cholmod_analyze_p(&A, perm.data(), nullptr, 0, &common);
    if (f && !ordered && common.lnz > (1.0 + opts.cholmod_reorder_growth) * lnz_at_order) {
      cholmod_free_factor(&f, &common);
      order_nodes(m);
      ordered = true;
      f = cholmod_analyze_p(&A, perm.data(), nullptr, 0, &common);
    }
    if (ordered) lnz_at_order = common.lnz, nnz_at_order = nnz;
    return f;
  }
  /// Kc = K without the off-diagonal 3×3 blocks whose nine entries are all zero; Kc's pattern
  /// version changes only when the kept blocks change. Assumes K's rows are made of whole blocks.
  void compress() {
    const int nn = K->n / 3;
    kc_rowptr.assign(std::size_t(K->n) + 1, 0);
    kc_col.clear();
    for (int a = 0; a < nn; ++a) {
      const int k0 = K->rowptr[std::size_t(3 * a)], width = K->rowptr[std::size_t(3 * a + 1)] - k0;
      keep.assign(std::size_t(width / 3), 0);
      for (int t = 0; t < width / 3; ++t) {
        bool any = K->col[std::size_t(k0 + 3 * t)] / 3 == a;
        for (int r = 0; r < 3 && !any; ++r)
          for (int c = 0; c < 3 && !any; ++c) any = K->val[std::size_t(K->rowptr[std::size_t(3 * a + r)] + 3 * t + c)] != 0.0;
        keep[std::size_t(t)] = any;
      }
      for (int r = 0; r < 3; ++r) {
        const int kr = K->rowptr[std::size_t(3 * a + r)];
        for (int t = 0; t < width / 3; ++t)
          if (keep[std::size_t(t)])
            for (int c = 0; c < 3; ++c) kc_col.push_back(K->col[std::size_t(kr + 3 * t + c)]);
        kc_rowptr[std::size_t(3 * a + r + 1)] = int(kc_col.size());
      }
    }
    if (Kc.n != K->n || kc_rowptr != Kc.rowptr || kc_col != Kc.col) {
      Kc.n = K->n;
      Kc.rowptr.swap(kc_rowptr);
      Kc.col.swap(kc_col);
      ++Kc.pattern_version;
    }
    Kc.val.resize(Kc.col.size());
    std::size_t w = 0;  // copy the kept values in the same order
    for (int a = 0; a < nn; ++a) {
      const int k0 = K->rowptr[std::size_t(3 * a)], width = K->rowptr[std::size_t(3 * a + 1)] - k0;
      for (int r = 0; r < 3; ++r) {
        const int kr = K->rowptr[std::size_t(3 * a + r)];
        const int kept = Kc.rowptr[std::size_t(3 * a + r + 1)] - Kc.rowptr[std::size_t(3 * a + r)];
        if (kept == width) {
          std::memcpy(&Kc.val[w], &K->val[std::size_t(kr)], sizeof(double) * std::size_t(width));
          w += std::size_t(width);
          continue;
        }
        for (int t = 0, q = Kc.rowptr[std::size_t(3 * a + r)]; t < width / 3 && q < Kc.rowptr[std::size_t(3 * a + r + 1)]; ++t)
          if (K->col[std::size_t(kr + 3 * t)] == Kc.col[std::size_t(q)]) {
            for (int c = 0; c < 3; ++c) Kc.val[w++] = K->val[std::size_t(kr + 3 * t + c)];
            q += 3;
          }
      }
    }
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
  static double since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  void factorize() {
    auto t0 = std::chrono::steady_clock::now();
    const CsrMatrix* M = K;
    if (opts.cholmod_drop_zero_blocks) {
      compress();
      M = &Kc;
    }
    cholmod_sparse A = view(*M);
    if (!L || analysed_pattern != M->pattern_version || analysed_for != M) {
      if (L) cholmod_free_factor(&L, &common);
      L = analyse(*M, A);
      SINTER_VERIFY(L && common.status >= CHOLMOD_OK, NumericalError,
                    "CHOLMOD analysis failed (status " << common.status << ")");
      analysed_pattern = M->pattern_version;
      analysed_for = M;
      ++n_analyse;
      times.analyse += since(t0);
      t0 = std::chrono::steady_clock::now();
    }
    cholmod_factorize(&A, L, &common);
    times.factorize += since(t0);
    times.factor_nonzeros = common.lnz;
    times.factor_flops = common.fl;
    if (common.status != CHOLMOD_OK) {
      // L->minor is the column of the permuted matrix where the factorization stopped (with a
      // supernodal factor: the first column of the failing supernode).
      long dof = -1;
      if (L->minor < L->n) dof = L->Perm ? long(static_cast<const int*>(L->Perm)[L->minor]) : long(L->minor);
      std::ostringstream os;
      os << "CHOLMOD factorization failed: the matrix is singular or not positive definite (status " << common.status
         << ", factor column " << L->minor << " of " << L->n << ")";
      throw NumericalFault(FaultKind::Singular, -1, {}, -1, os.str(), dof);
    }
    ++n_factor;
    // Cost of a factorization in factor applications. The factorization's flop rate grows with the
    // size of its dense blocks while an application stays bound by memory bandwidth, so the ratio
    // grows like sqrt(fl/lnz) rather than like fl/lnz. 0.84 is fitted to the ratios measured with
    // bench/solver_bench.cpp: 15.7 at fl/lnz = 352 and 30.7 at 1350 (the fit gives 15.8 and 30.9).
    factor_cost = common.lnz > 0 ? 0.84 * std::sqrt(common.fl / common.lnz) : 20.0;
    applications = 0.0;
    solves_with_factor = 0;
    refactor_next = false;
  }
  void apply(const Eigen::VectorXd& r, Eigen::VectorXd& z) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::size_t n = std::size_t(r.size());
    if (!B) B = cholmod_allocate_dense(n, 1, n, CHOLMOD_REAL, &common);
    std::memcpy(B->x, r.data(), n * sizeof(double));
    cholmod_solve2(CHOLMOD_A, L, B, nullptr, &X, nullptr, &Y, &E, &common);
    z.resize(long(n));
    std::memcpy(z.data(), X->x, n * sizeof(double));
    times.apply += since(t0);
    ++times.applications;
  }
};

CholmodSolver::CholmodSolver(const SolverOptions& opts) : impl_(std::make_unique<Impl>(opts)) {}
CholmodSolver::~CholmodSolver() = default;

void CholmodSolver::set_matrix(const CsrMatrix& K) {
  if (impl_->n_matrix >= 0 && impl_->n_matrix != K.n) invalidate();
  impl_->K = &K;
  impl_->n_matrix = K.n;
}

void CholmodSolver::invalidate() {
  if (impl_->L) cholmod_free_factor(&impl_->L, &impl_->common);
  impl_->perm.clear();  // a resumed run starts without an ordering too
  impl_->Kc = CsrMatrix{};
  impl_->refactor_next = false;
  impl_->skip_lag = impl_->lag_backoff = 0;
  for (cholmod_dense** d : {&impl_->B, &impl_->X})
    if (*d) cholmod_free_dense(d, &impl_->common);
}

SolveReport CholmodSolver::solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) {
  Impl& m = *impl_;
  SolveReport rep;
  auto pre = [&](const Eigen::VectorXd& r, Eigen::VectorXd& z) { m.apply(r, z); };
  // Lagged CG is given at most what a factorization costs: beyond that, refactoring is cheaper.
  const int lag = std::min(m.opts.lag_max_iterations, std::max(5, int(std::ceil(m.factor_cost))));
  if (m.skip_lag > 0) --m.skip_lag;
  else if (m.L && lag > 0 && !m.refactor_next) {
    // lagged: an older factor preconditions CG on the new matrix
    PcgResult r = pcg(*m.K, b, x, pre, m.opts.rtol, lag);
    rep.iterations = r.iterations;
    rep.residual = r.residual;
    m.applications += r.iterations + 1;
    ++m.solves_with_factor;
    // Renewal rule: refactor once the last solve cost more than the running average cost per solve
    // of this factor (factorization included), i.e. when keeping it no longer pays.
    if (r.iterations + 1 > (m.factor_cost + m.applications) / m.solves_with_factor) m.refactor_next = true;
    if (r.converged) {
      m.lag_backoff = 0;
      return rep;
    }
    // The matrix changes too fast for the old factor: factorize directly for the next 1, 2, 4 … 16
    // solves (doubling while lagging keeps failing), then try lagging again.
    m.lag_backoff = std::min(16, std::max(1, 2 * m.lag_backoff));
    m.skip_lag = m.lag_backoff;
  }
  m.factorize();
  rep.factorized = true;
  // CG with the fresh factor from the current iterate (a direct solve when starting from zero).
  PcgResult r = pcg(*m.K, b, x, pre, m.opts.rtol, 50);
  rep.iterations += r.iterations;
  rep.residual = r.residual;
  m.applications += r.iterations + 1;
  ++m.solves_with_factor;
  if (!r.converged) {
    std::ostringstream os;
    os << "CHOLMOD solve did not reach rtol " << m.opts.rtol << " with a fresh factor in " << r.iterations
       << " refinement iterations (relative residual " << r.residual << ")";
    throw NumericalFault(FaultKind::LinearSolve, -1, {}, -1, os.str());
  }
  return rep;
}

void CholmodSolver::set_rtol(double rtol) { impl_->opts.rtol = rtol; }

void CholmodSolver::set_ordering_hint(NodePairs pairs) { impl_->hint = std::move(pairs); }

long CholmodSolver::factorizations() const { return impl_->n_factor; }
long CholmodSolver::analyses() const { return impl_->n_analyse; }
CholmodSolver::Timings CholmodSolver::timings() const { return impl_->times; }

std::string CholmodSolver::summary() const {
  const Timings& t = impl_->times;
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "CHOLMOD: %ld analyses %.2f s (%ld node orderings), %ld factorizations %.2f s, %ld factor "
                "applications %.2f s",
                impl_->n_analyse, t.analyse, t.orderings, impl_->n_factor, t.factorize, t.applications, t.apply);
  return buf;
}

std::unique_ptr<LinearSolver> make_cholmod_solver(const SolverOptions& opts, const ProcessGroup& /*group*/) {
  return std::make_unique<CholmodSolver>(opts);
}

void parse_cholmod_options(SolverKeys& keys, SolverOptions& opts) {
  // lag_max_iterations belongs to the lagged reuse: with "fresh" it is an unknown key.
  const std::string reuse = keys.choice("cholmod_reuse", "fresh", {"fresh", "lagged"});
  opts.lag_max_iterations = reuse == "fresh" ? 0 : int(keys.integer("lag_max_iterations", 30));
  if (reuse == "lagged" && opts.lag_max_iterations < 1) keys.fail("lag_max_iterations", "must be >= 1");
  opts.cholmod_ordering = keys.choice("cholmod_ordering", "node-metis", {"node-metis", "node-amd", "metis", "nesdis", "amd"});
  opts.cholmod_reorder_growth = keys.nonnegative("cholmod_reorder_growth", opts.cholmod_reorder_growth);
}

double cholmod_step_bytes(const SolverOptions& /*opts*/, double n, std::string& model) {
  // Fitted to bench/RESULTS.md (scaling.sh): 39 MB, 106 MB, 1.27 GB, 5.18 GB at 1k, 10k, 100k,
  // 300k particles; the fit gives 37 MB, 101 MB, 1.25 GB, 5.17 GB. The fill of a nested-dissection
  // ordering of a 3-D graph grows like N^(4/3).
  model = "CHOLMOD: 35 MB + 1.6 kB N + 232 B N^(4/3)";
  return 35 * 1e6 + 1.6e3 * n + 232.0 * std::pow(n, 4.0 / 3.0);
}

void set_cholmod_factor_reuse(SolverOptions& opts, bool lagged) { opts.lag_max_iterations = lagged ? 30 : 0; }

}  // namespace sinter
