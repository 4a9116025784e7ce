#include "solvers/petsc_solver.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>

#include "solvers/petsc_solver_impl.hpp"

namespace sinter {

namespace petsc_detail {
PetscErrorCode shell_multiply(Mat S, Vec x, Vec y) {
  void* ctx = nullptr;
  PetscCall(MatShellGetContext(S, &ctx));
  auto* sc = static_cast<ShellContext*>(ctx);
  const PetscScalar* px;
  PetscScalar* py;
  if (!sc->scatter) {  // one process: the operator works on PETSc's arrays
    PetscCall(VecGetArrayRead(x, &px));
    PetscCall(VecGetArray(y, &py));
    sc->op->multiply(px, py);
    PetscCall(VecRestoreArray(y, &py));
    PetscCall(VecRestoreArrayRead(x, &px));
  } else {
    const int own = sc->op->owned_dofs();
    PetscCall(VecScatterBegin(sc->scatter, x, sc->ghost, INSERT_VALUES, SCATTER_FORWARD));
    PetscCall(VecGetArrayRead(x, &px));
    std::copy(px, px + own, sc->xw.begin());
    PetscCall(VecRestoreArrayRead(x, &px));
    PetscCall(VecScatterEnd(sc->scatter, x, sc->ghost, INSERT_VALUES, SCATTER_FORWARD));
    sc->op->multiply(sc->xw.data(), sc->yw.data());
    PetscCall(VecGetArray(y, &py));
    std::copy(sc->yw.begin(), sc->yw.begin() + own, py);
    PetscCall(VecRestoreArray(y, &py));
  }
  ++sc->products;
  return 0;
}
}  // namespace petsc_detail

using namespace petsc_detail;

PetscSolver::PetscSolver(const SolverOptions& opts, const ProcessGroup& group) : impl_(std::make_unique<Impl>()) {
  ensure_petsc_initialized();
  impl_->opts = opts;
  impl_->group = group;
  insert_default_petsc_options(opts.petsc_options);
  // GAMG's Chebyshev smoothers estimate their largest eigenvalue themselves, not from the one that
  // smoothed aggregation computed (-pc_gamg_use_sa_esteig 0). With the latter the estimate can fall
  // short on these near-mechanical networks, and the V-cycle is then indefinite: CG stopped with
  // DIVERGED_INDEFINITE_PC on cases/nio-ysz-small at step 20 and on cases/small on 2 processes at
  // step 13. (Symmetric SOR smoothing also cures it, at a much higher cost per step: docs/method.md.)
  // Set only when GAMG is the preconditioner, so that another -pc_type leaves no unused option.
  {
    char pc_type[64] = "";
    PetscBool set = PETSC_FALSE;
    PetscOptionsGetString(nullptr, nullptr, "-pc_type", pc_type, sizeof pc_type, &set);
    if (!set || std::strcmp(pc_type, PCGAMG) == 0) {
      insert_default_petsc_options("-pc_gamg_use_sa_esteig 0");
      // The smoothers precondition with the inverses of the 3×3 diagonal blocks (point-block
      // Jacobi), not of the scalar diagonal: a particle held by few contacts is stiff along them and
      // soft across (c_t ≪ c_n), which the scalar diagonal cannot see. Fewer CG iterations at about
      // the same cost each: cases/nio-ysz to ε 0.25 10,799 against 13,056, the full-size
      // lsm-ysz-pf bilayer 649 against 1,076 in three steps from green (bench/RESULTS.md).
      insert_default_petsc_options("-mg_levels_pc_type pbjacobi");
      // GAMG forms each coarse operator with MatPtAP and, on several processes, keeps the product's
      // intermediate matrices for a reuse that never comes here (a new setup recomputes every level
      // unless -pc_gamg_reuse_interpolation is on): -mat_product_clear frees them. That lowers a
      // rank's peak on several processes with bit-identical results, but raised a serial run's
      // peak heap (docs/method.md): parallel runs only.
      PetscBool reuse = PETSC_FALSE, given = PETSC_FALSE;
      PetscOptionsGetBool(nullptr, nullptr, "-pc_gamg_reuse_interpolation", &reuse, &given);
      if (!reuse && !group.serial()) {
        insert_default_petsc_options("-mat_product_clear");
        PetscBool used = PETSC_FALSE;  // the query marks a default as used: never reported "unused"
        PetscOptionsHasName(nullptr, nullptr, "-mat_product_clear", &used);
      }
    }
  }
  impl_->create_ksp();
}

void PetscSolver::Impl::create_ksp() {
  check(KSPCreate(group.comm(), &ksp), "KSPCreate");
  check(KSPSetType(ksp, KSPCG), "KSPSetType");
  PC pc;
  KSPGetPC(ksp, &pc);
  check(PCSetType(pc, PCGAMG), "PCSetType");
  // Drop the pattern's explicit zeros (pairs not yet bonded, see pattern_skin) from GAMG's graph:
  // PETSc 3.18 keeps them by default (threshold -1), and aggregates then join unbonded neighbours
  // (300,000 particles with pattern_skin 0.1: 63 iterations against 35).
  PetscReal threshold[1] = {0.0};
  check(PCGAMGSetThreshold(pc, threshold, 1), "PCGAMGSetThreshold");
  check(KSPSetTolerances(ksp, opts.rtol, 1e-300, PETSC_DEFAULT, opts.max_iterations), "KSPSetTolerances");
  check(KSPSetInitialGuessNonzero(ksp, PETSC_TRUE), "KSPSetInitialGuessNonzero");
  check(KSPSetFromOptions(ksp), "KSPSetFromOptions");  // last: the options database wins
  // CG stops on the true residual ‖b − A x‖ ≤ rtol ‖b‖ (what `rtol` promises), not on PETSc's
  // default preconditioned norm ‖B(b − A x)‖: with GAMG the latter let a step of the full-size
  // lsm-ysz-pf bilayer end at a relative residual of 5e-10 in that norm while one particle's force
  // was off by 1e-6 of the largest sintering force (the equilibrium check failed at step 1). The
  // true norm costs one dot product per iteration. Other Krylov methods keep their own default
  // (GMRES with left preconditioning has no unpreconditioned norm); -ksp_norm_type overrides.
  PetscBool user_norm = PETSC_FALSE, cg = PETSC_FALSE;
  PetscOptionsHasName(nullptr, nullptr, "-ksp_norm_type", &user_norm);
  check(PetscObjectTypeCompare(reinterpret_cast<PetscObject>(ksp), KSPCG, &cg), "KSPGetType");
  if (cg && !user_norm) check(KSPSetNormType(ksp, KSP_NORM_UNPRECONDITIONED), "KSPSetNormType");
  // One application of the preconditioner (-ksp_type preonly with -pc_type lu or cholesky and a
  // solver package: MUMPS, SuperLU_DIST): it starts from zero (PETSc refuses a guess there) and is
  // rebuilt for every matrix, since an old factorization applied once would be the wrong answer.
  PetscBool preonly = PETSC_FALSE;
  check(PetscObjectTypeCompare(reinterpret_cast<PetscObject>(ksp), KSPPREONLY, &preonly), "KSPGetType");
  if (preonly) {
    direct = true;
    check(KSPSetInitialGuessNonzero(ksp, PETSC_FALSE), "KSPSetInitialGuessNonzero");
  }
}

PetscSolver::~PetscSolver() = default;

std::string PetscSolver::name() const {
  KSPType kt;
  PCType pt;
  PC pc;
  KSPGetType(impl_->ksp, &kt);
  KSPGetPC(impl_->ksp, &pc);
  if (impl_->inner) pc = impl_->inner;
  PCGetType(pc, &pt);
  return std::string("petsc(") + (kt ? kt : "?") + "+" + (pt ? pt : "?") + ")";
}

void PetscSolver::set_rtol(double rtol) {
  PetscBool user = PETSC_FALSE;
  PetscOptionsHasName(nullptr, nullptr, "-ksp_rtol", &user);
  if (user || rtol == impl_->opts.rtol) return;
  impl_->opts.rtol = rtol;
  PetscReal old_rtol, abstol, dtol;
  PetscInt maxits;
  check(KSPGetTolerances(impl_->ksp, &old_rtol, &abstol, &dtol, &maxits), "KSPGetTolerances");
  check(KSPSetTolerances(impl_->ksp, rtol, abstol, dtol, maxits), "KSPSetTolerances");
}

void PetscSolver::set_coordinates(const Eigen::VectorXd& xyz) {
  // The rigid-body modes and the border correction's initial guess use them.
  if (impl_->opts.near_null_space == "rigid" || impl_->border >= 0) impl_->coords = xyz;
}

void PetscSolver::set_matrix(const CsrMatrix& K) {
  Impl& m = *impl_;
  const bool serial = m.group.serial();
  SINTER_VERIFY(!serial || K.all_rows(), std::logic_error, "PetscSolver: a serial solver needs all rows of K");
  // Serial: PETSc works on K's own arrays (no copy: a second copy of K would be a third of a step's
  // memory). Distributed: the rows are copied into PETSc's parallel matrix, whose values are then
  // updated in place. Either way the Mat is rebuilt when the pattern changes or another matrix is passed.
  const bool same = m.A && m.pattern == K.pattern_version && m.n == K.n && m.row0 == K.row0 && m.rows == K.rows() &&
                    m.val == K.val.data() && m.col == K.col.data() && m.rowptr == K.rowptr.data();
  static_assert(sizeof(PetscInt) == sizeof(int), "PETSc must use 32-bit indices, as CsrMatrix does");
  if (!same) {
    if (m.A) MatDestroy(&m.A);
    if (m.S) MatDestroy(&m.S);  // made again below, of the new size (collectively, as A)
    if (m.n != K.n || m.rows != K.rows()) {
      if (m.b) VecDestroy(&m.b);
      if (m.x) VecDestroy(&m.x);
      m.shell.free();  // its scatter was made for the old x
      create_vector(m.group, K.rows(), K.n, &m.b);
      check(VecDuplicate(m.b, &m.x), "VecDuplicate");
    }
    m.n = K.n;
    m.row0 = K.row0;
    m.rows = K.rows();
    if (serial) {
      check(MatCreateSeqAIJWithArrays(PETSC_COMM_SELF, K.n, K.n, const_cast<int*>(K.rowptr.data()),
                                      const_cast<int*>(K.col.data()), const_cast<double*>(K.val.data()), &m.A),
            "MatCreateSeqAIJWithArrays");
      check(MatSetBlockSize(m.A, 3), "MatSetBlockSize");
    } else {
      check(MatCreate(m.group.comm(), &m.A), "MatCreate");
      check(MatSetSizes(m.A, K.rows(), K.rows(), K.n, K.n), "MatSetSizes");
      check(MatSetBlockSize(m.A, 3), "MatSetBlockSize");
      check(MatSetType(m.A, MATMPIAIJ), "MatSetType");
      check(MatMPIAIJSetPreallocationCSR(m.A, K.rowptr.data(), K.col.data(), K.val.data()),
            "MatMPIAIJSetPreallocationCSR");
    }
    check(MatSetOption(m.A, MAT_SYMMETRIC, PETSC_TRUE), "MatSetOption");
    check(MatSetOption(m.A, MAT_SPD, PETSC_TRUE), "MatSetOption");
    m.pattern = K.pattern_version;
    m.have_pc = false;  // a preconditioner of the old Mat refers to freed arrays
    m.val = K.val.data();
    m.col = K.col.data();
    m.rowptr = K.rowptr.data();
  } else if (serial) {
    // Same arrays, new values: tell PETSc the matrix changed (a fresh setup, or a lagged one, follows).
    // (Getting and restoring the array, which is K.val itself, increases the Mat's state.)
    PetscScalar* v;
    check(MatSeqAIJGetArray(m.A, &v), "MatSeqAIJGetArray");
    check(MatSeqAIJRestoreArray(m.A, &v), "MatSeqAIJRestoreArray");
  } else {
    check(MatUpdateMPIAIJWithArray(m.A, K.val.data()), "MatUpdateMPIAIJWithArray");  // sorted columns
  }
  m.attach_near_null_space();
  if (m.shell.op) {
    // K·x from the contacts' blocks in CG and in the finest level's smoother; the preconditioner
    // is built from the assembled matrix.
    const ContactOperator& op = *m.shell.op;
    SINTER_VERIFY(op.owned_dofs() == K.rows() && (!serial || op.n_dofs() == K.n), std::logic_error,
                  "PetscSolver: the operator does not match K");
    // A rank's ghosts may change while another's stay, and a scatter is made by all ranks together.
    if (!serial && m.group.max(m.shell.layout != op.layout_version() ? 1.0 : 0.0) > 0.0) {
      // The ghosts' values come from their owners: a scatter from the global x into xw's tail.
      m.shell.free();
      m.shell.xw.assign(std::size_t(op.n_dofs()), 0.0);
      m.shell.yw.assign(std::size_t(op.n_dofs()), 0.0);
      const int ng = 3 * int(op.ghosts().size());
      std::vector<PetscInt> from(static_cast<std::size_t>(ng));
      for (std::size_t g = 0; g < op.ghosts().size(); ++g)
        for (int k = 0; k < 3; ++k) from[3 * g + std::size_t(k)] = 3 * op.ghosts()[g] + k;
      IS is;
      check(ISCreateGeneral(PETSC_COMM_SELF, ng, from.data(), PETSC_COPY_VALUES, &is), "ISCreateGeneral");
      check(VecCreateSeqWithArray(PETSC_COMM_SELF, 1, ng, m.shell.xw.data() + op.owned_dofs(), &m.shell.ghost),
            "VecCreateSeqWithArray");
      check(VecScatterCreate(m.x, is, m.shell.ghost, nullptr, &m.shell.scatter), "VecScatterCreate");
      ISDestroy(&is);
      m.shell.layout = op.layout_version();
    }
    if (!m.S) {
      check(MatCreateShell(m.group.comm(), K.rows(), K.rows(), K.n, K.n, &m.shell, &m.S), "MatCreateShell");
      check(MatShellSetOperation(m.S, MATOP_MULT, reinterpret_cast<void (*)(void)>(shell_multiply)),
            "MatShellSetOperation");
      check(MatShellSetOperation(m.S, MATOP_MULT_TRANSPOSE, reinterpret_cast<void (*)(void)>(shell_multiply)),
            "MatShellSetOperation");  // K is symmetric (for Krylov methods that ask for Kᵀx)
      check(MatSetBlockSize(m.S, 3), "MatSetBlockSize");
      check(MatSetOption(m.S, MAT_SYMMETRIC, PETSC_TRUE), "MatSetOption");
      check(MatSetOption(m.S, MAT_SPD, PETSC_TRUE), "MatSetOption");
    } else {
      // New values: an assembly gives the shell a new state, as for an assembled matrix that changed.
      check(MatAssemblyBegin(m.S, MAT_FINAL_ASSEMBLY), "MatAssemblyBegin");
      check(MatAssemblyEnd(m.S, MAT_FINAL_ASSEMBLY), "MatAssemblyEnd");
    }
    if (m.border >= 0) m.wrap_border();
    check(KSPSetOperators(m.ksp, m.S, m.A), "KSPSetOperators");
    if (m.inner) check(PCSetOperators(m.inner, m.S, m.A), "PCSetOperators");
  } else {
    check(KSPSetOperators(m.ksp, m.A, m.A), "KSPSetOperators");
  }
}

bool PetscSolver::uses_operator() const { return impl_->opts.matrix_free; }

void PetscSolver::set_operator(const ContactOperator* op) {
  Impl& m = *impl_;
  if (!uses_operator()) return;
  m.shell.op = op;  // the shell is remade with the Mat of a new pattern (set_matrix)
}

long PetscSolver::operator_products() const { return impl_->shell.products; }

SolveReport PetscSolver::solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) {
  Impl& m = *impl_;
  // b and x hold every unknown (x is then gathered to every rank), or, on several processes, only
  // this rank's rows (x stays here).
  const bool local = !m.group.serial() && b.size() == m.rows && m.rows != m.n;
  const Eigen::Index off = local ? 0 : m.row0;
  PetscScalar* p;
  VecGetArray(m.b, &p);
  copy_doubles(p, b.data() + off, m.rows);
  VecRestoreArray(m.b, &p);
  if (x.size() != (local ? m.rows : m.n)) x.setZero(local ? m.rows : m.n);
  VecGetArray(m.x, &p);
  copy_doubles(p, x.data() + off, m.rows);
  VecRestoreArray(m.x, &p);
  KSPConvergedReason reason;
  PetscInt its = 0;
  bool fresh = m.direct || !(m.opts.petsc_lagged && m.have_pc && m.reuse_next);
  if (!fresh) {
    // The old preconditioner on the new matrix, with an iteration cap: past it, a fresh setup
    // would have been cheaper, so build one and go on from the iterate reached.
    PetscReal rtol, abstol, dtol;
    PetscInt maxit;
    check(KSPGetTolerances(m.ksp, &rtol, &abstol, &dtol, &maxit), "KSPGetTolerances");
    const PetscInt cap = std::min<PetscInt>(maxit, PetscInt(m.fresh_iterations + m.opts.pc_setup_iterations));
    check(KSPSetTolerances(m.ksp, rtol, abstol, dtol, cap), "KSPSetTolerances");
    check(KSPSetReusePreconditioner(m.ksp, PETSC_TRUE), "KSPSetReusePreconditioner");
    if (m.inner) check(PCSetReusePreconditioner(m.inner, PETSC_TRUE), "PCSetReusePreconditioner");
    const PetscErrorCode ierr = KSPSolve(m.ksp, m.b, m.x);
    check(KSPSetTolerances(m.ksp, rtol, abstol, dtol, maxit), "KSPSetTolerances");
    check(ierr, "KSPSolve");
    KSPGetConvergedReason(m.ksp, &reason);
    KSPGetIterationNumber(m.ksp, &its);
    ++m.reused_solves;
    if (reason > 0) {
      // Refresh when this solve cost more than the average solve since the setup, setup included.
      ++m.solves_since_setup;
      m.cost_since_setup += double(its);
      m.reuse_next = double(its) <= m.cost_since_setup / m.solves_since_setup;
    } else {
      fresh = true;  // cap reached (or any other failure of the old preconditioner)
    }
  }
  PetscInt lagged_its = fresh ? its : 0;
  if (fresh) {
    check(KSPSetReusePreconditioner(m.ksp, PETSC_FALSE), "KSPSetReusePreconditioner");
    if (m.inner) check(PCSetReusePreconditioner(m.inner, PETSC_FALSE), "PCSetReusePreconditioner");
    check(KSPSolve(m.ksp, m.b, m.x), "KSPSolve");
    KSPGetConvergedReason(m.ksp, &reason);
    KSPGetIterationNumber(m.ksp, &its);
    ++m.setups;
    m.have_pc = true;
    m.fresh_iterations = int(its);
    m.solves_since_setup = 1;
    m.cost_since_setup = m.opts.pc_setup_iterations + double(its);
    m.reuse_next = true;
    its += lagged_its;
  }
  m.iterations += its;
  const PetscScalar* q;
  VecGetArrayRead(m.x, &q);
  copy_doubles(x.data() + off, q, m.rows);
  VecRestoreArrayRead(m.x, &q);
  if (!local) m.group.share_node_segments(x, m.n / 3);  // every rank gets all of x
  SolveReport rep;
  rep.iterations = int(its);
  rep.factorized = fresh;
  PetscReal rnorm = 0, bnorm = 0;
  KSPGetResidualNorm(m.ksp, &rnorm);
  VecNorm(m.b, NORM_2, &bnorm);
  rep.residual = bnorm > 0 ? rnorm / bnorm : 0.0;
  if (reason <= 0) {
    std::ostringstream os;
    os << "PETSc KSP did not converge: reason " << KSPConvergedReasons[reason] << " after " << its
       << " iterations (relative residual " << rep.residual << ")";
    const bool indefinite = reason == KSP_DIVERGED_INDEFINITE_PC || reason == KSP_DIVERGED_INDEFINITE_MAT;
    throw NumericalFault(indefinite ? FaultKind::Singular : FaultKind::LinearSolve, -1, {}, -1, os.str());
  }
  return rep;
}

void PetscSolver::invalidate() { impl_->have_pc = false; }

void PetscSolver::release() {
  Impl& m = *impl_;
  // The preconditioner's levels and the Mat on K's old arrays: both would be rebuilt for the new
  // pattern anyway (have_pc is false then), so they go before the new K is allocated.
  // (PCReset leaves GAMG's level solvers holding the old sizes in PETSc 3.18: a new KSP is built.)
  // Without a Mat the KSP holds nothing built (operators are set with one): a stop's release and
  // the rebuild right after it then create one KSP, not two.
  if (!m.A) return;
  m.free_border();
  KSPDestroy(&m.ksp);  // the constructor made one, and every release makes the next
  MatDestroy(&m.A);
  if (m.S) MatDestroy(&m.S);
  m.create_ksp();
  m.have_pc = false;
  m.val = nullptr;
  m.col = nullptr;
  m.rowptr = nullptr;
}
double PetscSolver::preferred_pattern_skin() const { return impl_->opts.petsc_lagged ? 0.1 : 0.0; }
bool PetscSolver::offers(const std::type_info& capability) const {
  if (capability == typeid(OperatorInput)) return uses_operator();
  if (capability == typeid(BorderCorrection)) return corrects_border();
  return true;
}
long PetscSolver::setups() const { return impl_->setups; }
long PetscSolver::reused_solves() const { return impl_->reused_solves; }

std::string PetscSolver::summary() const {
  const Impl& m = *impl_;
  std::ostringstream os;
  os << "PETSc: " << m.setups << " preconditioner setups, " << m.reused_solves << " solves on an older one, "
     << m.iterations << " iterations";
  if (m.shell.products > 0) os << ", " << m.shell.products << " matrix-free products K·x";
  return os.str();
}

std::unique_ptr<LinearSolver> make_petsc_solver(const SolverOptions& opts, const ProcessGroup& group) {
  return std::make_unique<PetscSolver>(opts, group);
}

void parse_petsc_options(SolverKeys& keys, SolverOptions& opts) {
  opts.petsc_options = keys.string("petsc_options", "");
  std::istringstream in(opts.petsc_options);
  std::string tok;
  bool prev_value = true;  // a value may follow only an option
  while (in >> tok) {
    const bool is_opt = is_petsc_option_token(tok);
    if (!is_opt && prev_value) keys.fail("petsc_options", "\"" + tok + "\" is not a PETSc option (options start with '-')");
    prev_value = !is_opt;
  }
  opts.petsc_lagged = keys.choice("petsc_reuse", "lagged", {"fresh", "lagged"}) == "lagged";
  opts.pc_setup_iterations = keys.positive("pc_setup_iterations", opts.pc_setup_iterations);
  opts.near_null_space = keys.choice("near_null_space", opts.near_null_space, {"rigid", "translations"});
  opts.matrix_free = keys.boolean("matrix_free", opts.matrix_free);
  opts.petsc_split_plate = keys.boolean("petsc_split_plate", opts.petsc_split_plate);
}

double petsc_step_bytes(const SolverOptions& opts, double n, std::string& model) {
  // Fitted to bench/RESULTS.md (scaling.sh): PETSc works on the assembled matrix in place; GAMG
  // 84 MB, 440 MB, 1.25 GB, 4.13 GB at 10k, 100k, 300k, 1M particles (the fit gives 76 MB,
  // 445 MB, 1.27 GB, 4.14 GB).
  if (opts.petsc_options.find("hypre") != std::string::npos) {
    model = "PETSc CG + BoomerAMG: 35 MB + 8.5 kB N";
    return 35 * 1e6 + 8.5e3 * n;
  }
  model = "PETSc CG + GAMG: 35 MB + 4.1 kB N";
  return 35 * 1e6 + 4.1e3 * n;
}

}  // namespace sinter
