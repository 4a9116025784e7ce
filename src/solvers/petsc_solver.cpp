#include "solvers/petsc_solver.hpp"

#include <petscksp.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>

#include "core/error.hpp"

namespace sinter {

namespace {
void check(PetscErrorCode ierr, const char* what) {
  SINTER_VERIFY(ierr == 0, NumericalError, "PETSc call failed: " << what << " (error " << int(ierr) << ")");
}
/// Copies count doubles; nothing for count 0 (a rank without rows gets null arrays from PETSc).
void copy_doubles(double* dst, const double* src, int count) {
  if (count > 0) std::memcpy(dst, src, sizeof(double) * std::size_t(count));
}
/// A vector of `rows` entries on this rank out of n: sequential on one process (as fast as before).
void create_vector(const ProcessGroup& g, int rows, int n, Vec* v) {
  if (g.serial()) check(VecCreateSeq(PETSC_COMM_SELF, n, v), "VecCreateSeq");
  else check(VecCreateMPI(g.comm(), rows, n, v), "VecCreateMPI");
}
/// What the matrix-free Mat (MATSHELL) applies: K from its contacts' blocks. On several processes
/// the operator works on local vectors [owned | ghosts]: the owned part is copied in, the ghosts
/// come through a scatter from the other ranks, and the owned rows of the result are copied out.
struct ShellContext {
  const ContactOperator* op = nullptr;
  long products = 0;
  // Distributed run only:
  std::uint64_t layout = ~std::uint64_t(0);  // the operator's layout the scatter was built for
  std::vector<double> xw, yw;                // local vectors
  Vec ghost = nullptr;                       // the ghost part of xw, as a sequential Vec
  VecScatter scatter = nullptr;              // global x → ghost
  void free() {
    if (scatter) VecScatterDestroy(&scatter);
    if (ghost) VecDestroy(&ghost);
    layout = ~std::uint64_t(0);
  }
  ~ShellContext() { free(); }
};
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
void ensure_initialized() {
  PetscBool init = PETSC_FALSE;
  PetscInitialized(&init);
  if (!init) {
    check(PetscInitializeNoArguments(), "PetscInitializeNoArguments");
    // Library use without PetscEnvironment (tests): finalize at exit.
    std::atexit([] { PetscFinalize(); });
  }
}
}  // namespace

PetscEnvironment::PetscEnvironment(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  static char prog[] = "sinter";
  argv.push_back(prog);
  std::vector<std::string> copy = args;
  for (auto& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  int argc = int(argv.size()) - 1;
  char** pargv = argv.data();
  PetscBool init = PETSC_FALSE;
  PetscInitialized(&init);
  SINTER_VERIFY(!init, NumericalError, "PETSc is already initialized");
  check(PetscInitialize(&argc, &pargv, nullptr, nullptr), "PetscInitialize");
}

PetscEnvironment::~PetscEnvironment() { PetscFinalize(); }

void insert_default_petsc_options(const std::string& options) {
  ensure_initialized();
  std::istringstream in(options);
  std::vector<std::string> tok;
  for (std::string t; in >> t;) tok.push_back(t);
  for (std::size_t k = 0; k < tok.size(); ++k) {
    const std::string& name = tok[k];
    SINTER_VERIFY(is_petsc_option_token(name), InputError,
                  "PETSc option string: expected an option starting with '-', got \"" << name << "\"");
    std::string value;
    if (k + 1 < tok.size() && !is_petsc_option_token(tok[k + 1])) value = tok[++k];
    PetscBool set = PETSC_FALSE;
    PetscOptionsHasName(nullptr, nullptr, name.c_str(), &set);
    if (!set)
      check(PetscOptionsSetValue(nullptr, name.c_str(), value.empty() ? nullptr : value.c_str()),
            "PetscOptionsSetValue");
  }
}

std::vector<std::string> unused_petsc_options() {
  std::vector<std::string> out;
  PetscInt n = 0;
  char** names = nullptr;
  char** values = nullptr;
  if (PetscOptionsLeftGet(nullptr, &n, &names, &values) != 0) return out;
  for (PetscInt k = 0; k < n; ++k) out.push_back(std::string("-") + names[k]);
  PetscOptionsLeftRestore(nullptr, &n, &names, &values);
  return out;
}

struct PetscSolver::Impl {
  SolverOptions opts;
  ProcessGroup group;
  int row0 = 0, rows = 0;  // the rows this rank holds (all of them in a serial run)
  Mat A = nullptr;
  Mat S = nullptr;     // matrix-free K (MATSHELL over `shell`), the Krylov operator when set
  ShellContext shell;  // the operator S applies
  KSP ksp = nullptr;
  Vec b = nullptr, x = nullptr;
  std::uint64_t pattern = 0;
  int n = 0;
  const double* val = nullptr;  // the CsrMatrix arrays A was made on (A uses them in place)
  const int* col = nullptr;
  const int* rowptr = nullptr;
  // Lagged preconditioner: whether the current one may serve the next matrix, and the account of
  // the solves since it was built (in CG iterations, the setup counted as pc_setup_iterations).
  bool have_pc = false, reuse_next = false;
  bool direct = false;  // -ksp_type preonly (a direct solve, e.g. -pc_type lu with MUMPS): never lagged
  int fresh_iterations = 0, solves_since_setup = 0;
  double cost_since_setup = 0.0;
  long setups = 0, reused_solves = 0, iterations = 0;
  Eigen::VectorXd coords;
  // Border correction (set_border_dof). K, which M (the configured preconditioner, `inner`) is
  // built from, lacks the couplings c of one unknown d (the plate's vertical velocity) that the
  // operator S has. With K̂ the rest of S (without row and column d) and k = S_dd, S⁻¹ by blocks is
  // [K̂⁻¹ 0; 0 0] + v vᵀ / σ with v = [K̂⁻¹c; −1] and the Schur complement σ = k − cᵀK̂⁻¹c. The shell
  // applies P = [M̂ 0; 0 0] + v vᵀ / σ (M̂: M with entry d zero in and out), w ≈ K̂⁻¹c from a few CG
  // steps: P is symmetric positive definite when M is and σ > 0, which the steps guarantee.
  int border = -1;
  PC inner = nullptr;
  Vec bv = nullptr, bscratch = nullptr;  // v, and a work vector of the shell's apply
  double sigma = 0, sigma_ratio = 0;
  // CG steps for w (from the uniform-compression guess). On the 300,000-particle column σ/k came
  // out 1.85e-2, 1.90e-4, 1.83e-4 and 1.76e-4 after 0, 1, 2 and 3 steps, and 4 sintering steps
  // took 215, 164, 163 and 160 CG iterations (177 with the plate in K).
  static constexpr int border_iterations = 2;
  bool border_active = false;  // false: c = 0 (d is pinned, or no contact holds the plate): P = M
  ~Impl() {
    if (A) MatDestroy(&A);
    if (S) MatDestroy(&S);
    free_border();
    if (ksp) KSPDestroy(&ksp);
    if (b) VecDestroy(&b);
    if (x) VecDestroy(&x);
  }
  void free_border() {
    if (inner) PCDestroy(&inner);
    if (bv) VecDestroy(&bv);
    if (bscratch) VecDestroy(&bscratch);
    border_active = false;
  }
  /// Sets entry `border` of v to value on the rank that holds it (no communication).
  PetscErrorCode set_border_entry(Vec v, double value) const {
    if (border < row0 || border >= row0 + rows) return 0;
    PetscScalar* a;
    PetscCall(VecGetArray(v, &a));
    a[border - row0] = value;
    PetscCall(VecRestoreArray(v, &a));
    return 0;
  }
  /// Puts the configured preconditioner inside the border shell (once per KSP; border ≥ 0, and an
  /// iterative method: corrects_border).
  void wrap_border();
  PetscErrorCode border_setup();
  static PetscErrorCode border_setup_cb(PC pc);
  static PetscErrorCode border_apply_cb(PC pc, Vec r, Vec y);
  static PetscErrorCode border_view_cb(PC pc, PetscViewer viewer);
  /// The KSP as the options set it up (CG + GAMG unless the options database says otherwise).
  void create_ksp();
  /// Whether set_coordinates gave coordinates for the current matrix: all nodes', or this rank's
  /// rows (true as well on a rank without rows, which must join the collective calls that use them).
  bool have_coords() const { return coords.size() == n || coords.size() == rows; }
  /// This rank's rows of the node coordinates (have_coords()).
  const double* local_coords() const { return coords.data() + (coords.size() == n ? row0 : 0); }
  void attach_near_null_space() {
    if (!have_coords() || opts.near_null_space != "rigid") return;
    const double* xyz = local_coords();
    Vec c;
    create_vector(group, rows, n, &c);
    check(VecSetBlockSize(c, 3), "VecSetBlockSize");
    PetscScalar* pc;
    VecGetArray(c, &pc);
    copy_doubles(pc, xyz, rows);
    VecRestoreArray(c, &pc);
    MatNullSpace ns;
    // Rigid-body modes: translations are exact for clusters, rotations are near-null since c_t << c_n.
    check(MatNullSpaceCreateRigidBody(c, &ns), "MatNullSpaceCreateRigidBody");
    check(MatSetNearNullSpace(A, ns), "MatSetNearNullSpace");
    MatNullSpaceDestroy(&ns);
    VecDestroy(&c);
  }
};

PetscSolver::PetscSolver(const SolverOptions& opts, const ProcessGroup& group) : impl_(std::make_unique<Impl>()) {
  ensure_initialized();
  impl_->opts = opts;
  impl_->group = group;
  insert_default_petsc_options(opts.petsc_options);
  // GAMG's Chebyshev smoothers estimate their largest eigenvalue themselves, not from the one that
  // smoothed aggregation computed (-pc_gamg_use_sa_esteig 0). With the latter the estimate can fall
  // short on these near-mechanical networks, and the V-cycle is then indefinite: CG stopped with
  // DIVERGED_INDEFINITE_PC on cases/nio-ysz-small at step 20 and on cases/small on 2 processes at
  // step 13. (Symmetric SOR smoothing also cures it, but made a 300,000-particle step 2.1× slower.)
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
      // unless -pc_gamg_reuse_interpolation is on): -mat_product_clear frees them. 100,000 particles
      // on 2 processes: 415 → 326 MB per rank, bit-identical results (bench/RESULTS.md). On one
      // process it raised a run's peak heap instead (334 → 402 MB at 100,000): parallel runs only.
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

void PetscSolver::Impl::wrap_border() {
  if (inner) return;
  PC pc, shell;
  check(KSPGetPC(ksp, &pc), "KSPGetPC");
  check(PetscObjectReference(reinterpret_cast<PetscObject>(pc)), "PetscObjectReference");
  inner = pc;
  check(PCCreate(group.comm(), &shell), "PCCreate");
  check(PCSetType(shell, PCSHELL), "PCSetType");
  check(PCShellSetContext(shell, this), "PCShellSetContext");
  check(PCShellSetSetUp(shell, border_setup_cb), "PCShellSetSetUp");
  check(PCShellSetApply(shell, border_apply_cb), "PCShellSetApply");
  check(PCShellSetView(shell, border_view_cb), "PCShellSetView");
  check(PCShellSetName(shell, "top plate split off K: rank-one correction around the configured preconditioner"),
        "PCShellSetName");
  check(KSPSetPC(ksp, shell), "KSPSetPC");
  PCDestroy(&shell);  // the KSP holds it
}

PetscErrorCode PetscSolver::Impl::border_setup() {
  PetscCall(PCSetUp(inner));
  if (!bv) {
    PetscCall(VecDuplicate(b, &bv));
    PetscCall(VecDuplicate(b, &bscratch));
  }
  // Work vectors of the setup only: e_d, c, and CG's r, z, p, q (w is bv).
  Vec c, r, z, p, q, w = bv;
  for (Vec* v : {&c, &r, &z, &p, &q}) PetscCall(VecDuplicate(b, v));
  PetscCall(VecSet(z, 0.0));
  PetscCall(set_border_entry(z, 1.0));
  PetscCall(MatMult(S, z, c));  // S e_d: the border's column, c and its diagonal k
  PetscScalar k = 0;
  PetscCall(VecDot(z, c, &k));
  PetscCall(set_border_entry(c, 0.0));
  // w ≈ K̂⁻¹c by CG preconditioned by M̂ from a guess: the sample compressed uniformly under the
  // plate, −z/z_top on each vertical velocity (σ/k 1.85e-2 from it alone, 1.90e-4 after one step).
  PetscCall(VecSet(w, 0.0));
  if (have_coords()) {
    const double* xyz = local_coords();
    double ztop = 0;
    for (int kk = 2; kk < rows; kk += 3) ztop = std::max(ztop, xyz[kk]);
    ztop = group.max(ztop);  // the plate's height (its node has the largest z)
    PetscScalar* pw;
    PetscCall(VecGetArray(w, &pw));
    if (ztop > 0)
      for (int kk = 2; kk < rows; kk += 3) pw[kk] = -xyz[kk] / ztop;
    PetscCall(VecRestoreArray(w, &pw));
    PetscCall(set_border_entry(w, 0.0));
  }
  PetscCall(MatMult(S, w, q));
  PetscCall(set_border_entry(q, 0.0));
  PetscCall(VecWAXPY(r, -1.0, q, c));
  PetscScalar rz_old = 1;
  for (int it = 0; it < border_iterations; ++it) {
    PetscCall(PCApply(inner, r, z));
    PetscCall(set_border_entry(z, 0.0));
    PetscScalar rz = 0, pq = 0;
    PetscCall(VecDot(r, z, &rz));
    if (it == 0) PetscCall(VecCopy(z, p));
    else PetscCall(VecAYPX(p, rz / rz_old, z));
    rz_old = rz;
    PetscCall(MatMult(S, p, q));
    PetscCall(set_border_entry(q, 0.0));
    PetscCall(VecDot(p, q, &pq));
    if (!(pq > 0)) break;
    PetscCall(VecAXPY(w, rz / pq, p));
    PetscCall(VecAXPY(r, -rz / pq, q));
  }
  // w scaled to its energy-optimal multiple, the projection of K̂⁻¹c on it: then cᵀw ≤ cᵀK̂⁻¹c < k
  // (from zero, CG's iterates have that property themselves; the guess takes it away).
  PetscCall(MatMult(S, w, q));
  PetscCall(set_border_entry(q, 0.0));
  PetscScalar wq = 0, cw = 0;
  PetscCall(VecDot(w, q, &wq));
  PetscCall(VecDot(c, w, &cw));
  if (wq > 0) {
    PetscCall(VecScale(w, cw / wq));
    cw = cw * cw / wq;
  }
  for (Vec* v : {&c, &r, &z, &p, &q}) PetscCall(VecDestroy(v));
  sigma = k - cw;
  sigma_ratio = k > 0 ? sigma / k : 0.0;
  border_active = k > 0 && cw > 0 && sigma > 1e-12 * k;
  PetscCall(PetscInfo(inner, "border correction: k %g, c'w %g, sigma/k %g, %s\n", double(k), double(cw), sigma_ratio,
                      border_active ? "applied" : "not applied"));
  PetscCall(set_border_entry(w, -1.0));  // v = [w; −1]
  return 0;
}

PetscErrorCode PetscSolver::Impl::border_setup_cb(PC pc) {
  void* ctx = nullptr;
  PetscCall(PCShellGetContext(pc, &ctx));
  return static_cast<PetscSolver::Impl*>(ctx)->border_setup();
}
PetscErrorCode PetscSolver::Impl::border_view_cb(PC pc, PetscViewer viewer) {
  void* ctx = nullptr;
  PetscCall(PCShellGetContext(pc, &ctx));
  auto* m = static_cast<PetscSolver::Impl*>(ctx);
  PetscCall(PetscViewerASCIIPrintf(viewer, "  unknown %d split off, sigma/k %g (%s); inside:\n", m->border,
                                   m->sigma_ratio, m->border_active ? "applied" : "not applied"));
  PetscCall(PetscViewerASCIIPushTab(viewer));
  PetscCall(PCView(m->inner, viewer));
  PetscCall(PetscViewerASCIIPopTab(viewer));
  return 0;
}
PetscErrorCode PetscSolver::Impl::border_apply_cb(PC pc, Vec r, Vec y) {
  void* ctx = nullptr;
  PetscCall(PCShellGetContext(pc, &ctx));
  auto* m = static_cast<PetscSolver::Impl*>(ctx);
  if (!m->border_active) return PCApply(m->inner, r, y);
  // P r = M̂ r + v (vᵀ r) / σ.
  PetscCall(VecCopy(r, m->bscratch));
  PetscCall(m->set_border_entry(m->bscratch, 0.0));
  PetscCall(PCApply(m->inner, m->bscratch, y));
  PetscCall(m->set_border_entry(y, 0.0));
  PetscScalar t = 0;
  PetscCall(VecDot(m->bv, r, &t));
  PetscCall(VecAXPY(y, t / m->sigma, m->bv));
  return 0;
}

bool PetscSolver::corrects_border() const { return uses_operator() && impl_->opts.petsc_split_plate && !impl_->direct; }

void PetscSolver::set_border_dof(int dof) {
  Impl& m = *impl_;
  if (!corrects_border()) dof = -1;
  if (dof == m.border) return;
  m.border = dof;
  m.have_pc = false;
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

}  // namespace sinter
