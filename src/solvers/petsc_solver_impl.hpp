#pragma once
/// The PETSc backend's inside, shared by its files (petsc_solver.cpp: matrix, KSP and solve;
/// petsc_border.cpp: the border correction). Not for use outside the backend.
#include <petscksp.h>

#include <cstdint>
#include <cstring>
#include <vector>

#include "core/error.hpp"
#include "solvers/petsc_solver.hpp"

namespace sinter {

namespace petsc_detail {
inline void check(PetscErrorCode ierr, const char* what) {
  SINTER_VERIFY(ierr == 0, NumericalError, "PETSc call failed: " << what << " (error " << int(ierr) << ")");
}
/// Copies count doubles; nothing for count 0 (a rank without rows gets null arrays from PETSc).
inline void copy_doubles(double* dst, const double* src, int count) {
  if (count > 0) std::memcpy(dst, src, sizeof(double) * std::size_t(count));
}
/// A vector of `rows` entries on this rank out of n: sequential on one process.
inline void create_vector(const ProcessGroup& g, int rows, int n, Vec* v) {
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
/// MATOP_MULT of the matrix-free Mat: y = K x from the contacts' blocks (ShellContext).
PetscErrorCode shell_multiply(Mat S, Vec x, Vec y);
}  // namespace petsc_detail

struct PetscSolver::Impl {
  SolverOptions opts;
  ProcessGroup group;
  int row0 = 0, rows = 0;  // the rows this rank holds (all of them in a serial run)
  Mat A = nullptr;
  Mat S = nullptr;     // matrix-free K (MATSHELL over `shell`), the Krylov operator when set
  petsc_detail::ShellContext shell;  // the operator S applies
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
    petsc_detail::create_vector(group, rows, n, &c);
    petsc_detail::check(VecSetBlockSize(c, 3), "VecSetBlockSize");
    PetscScalar* pc;
    VecGetArray(c, &pc);
    petsc_detail::copy_doubles(pc, xyz, rows);
    VecRestoreArray(c, &pc);
    MatNullSpace ns;
    // Rigid-body modes: translations are exact for clusters, rotations are near-null since c_t << c_n.
    petsc_detail::check(MatNullSpaceCreateRigidBody(c, &ns), "MatNullSpaceCreateRigidBody");
    petsc_detail::check(MatSetNearNullSpace(A, ns), "MatSetNearNullSpace");
    MatNullSpaceDestroy(&ns);
    VecDestroy(&c);
  }
};

}  // namespace sinter
