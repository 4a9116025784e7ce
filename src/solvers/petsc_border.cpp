// The PETSc backend's border correction: the top plate's couplings split off K and restored to the
// preconditioner by a rank-one term (PetscSolver::set_border_dof).
#include "solvers/petsc_solver.hpp"

#include <algorithm>

#include "solvers/petsc_solver_impl.hpp"

namespace sinter {

using namespace petsc_detail;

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

}  // namespace sinter
