#include "solvers/quasi_static_sintering.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

#include "core/domain.hpp"
#include "core/error.hpp"
#include "parallel/null_space_share.hpp"
#include "parallel/partition.hpp"

namespace sinter {

namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// A solver's fault with the step, the particle of its unknown and the particles K leaves unheld
/// (collective in a distributed run: every rank's solver reports the same fault).
NumericalFault located(const Sample& s, const CsrMatrix& K, const BlockPattern& pattern, const NumericalFault& f,
                       const ProcessGroup& g) {
  std::ostringstream os;
  os << "step " << s.step + 1 << ": " << f.what();
  std::vector<std::int64_t> ids = g.all_of(unsupported_particles(s, K, pattern));
  if (f.dof >= 0) {
    os << " (unknown " << f.dof << ": " << describe_dof(s, f.dof) << ")";
    if (const std::int64_t id = particle_id(s, f.dof / 3); id >= 0) ids.insert(ids.begin(), id);
  }
  return NumericalFault(f.kind, s.step + 1, ids, f.contact, os.str(), f.dof);
}
}  // namespace

QuasiStaticSinterer::QuasiStaticSinterer(const SinteringLaws& law, const StepControl& ctl,
                                         std::unique_ptr<LinearSolver> solver, const ProcessGroup& group)
    : law_(law), ctl_(ctl), group_(group), solver_(std::move(solver)) {
  if (ctl_.pattern_skin < 0) {  // the backend's choice
    const auto* p = solver_->capability<PatternPreference>();
    ctl_.pattern_skin = p ? p->preferred_pattern_skin() : 0.0;
  }
  asm_.set_group(group_);
  // The contacts' blocks also give a share its residual check (K V on its rows from local vectors).
  asm_.set_record_operator(solver_->capability<OperatorInput>() || !group_.serial());
  SINTER_VERIFY(ctl.max_dh > 0 && ctl.max_displacement > 0 && ctl.growth >= 1.0 && ctl.h_floor > 0,
                InputError, "time-step control: max_dh, max_displacement, h_floor must be > 0 and growth >= 1");
}

int QuasiStaticSinterer::update_contacts(const Sample& s, ContactNetwork& net) {
  const std::size_t before = net.size();
  form_new_bonds(s, net, det_, ctl_.initial_bond, group_);  // split over the ranks, shared
  const Domain dom(s, group_);
  long mine = 0;  // the new contacts of the whole sample, each counted by one rank
  for (std::size_t c = before; c < net.size(); ++c) mine += counts_contact(dom, net, c) ? 1 : 0;
  return int(dom.sum(mine));
}

std::string QuasiStaticSinterer::solver_summary() const {
  std::string s = solver_->summary();
  if (fetched_)
    s += (s.empty() ? "" : "; ") + std::string("distributed state: ") + std::to_string(ghost_refreshes_) +
         " ghost fetches after the first, clusters' labels agreed in up to " + std::to_string(label_rounds_max_) +
         " rounds";
  return s;
}

double QuasiStaticSinterer::ghost_halo(const Sample& s) const {
  return 3.0 * s.max_radius() + std::max(0.0, ctl_.pattern_skin) * s.mean_radius();
}

void QuasiStaticSinterer::refresh_ghosts_if_moved(Sample& s, ContactNetwork& net) {
  if (!s.share.active) return;
  const std::size_t own = std::size_t(s.share.n_owned);
  if (!fetched_) {  // the share's first step: its ghosts are as make_share fetched them
    x_fetched_.assign(s.p.x.begin(), s.p.x.begin() + long(own));
    fetched_ = true;
    return;
  }
  double moved = 0.0;
  for (std::size_t a = 0; a < own; ++a) moved = std::max(moved, (s.p.x[a] - x_fetched_[a]).norm());
  if (group_.max(moved) <= 0.5 * s.max_radius()) return;
  refresh_ghosts(s, net, group_, ghost_halo(s), {&V_});
  ++ghost_refreshes_;
  x_fetched_.assign(s.p.x.begin(), s.p.x.begin() + long(own));
}

double QuasiStaticSinterer::assemble_system(const Sample& s, const ContactNetwork& net, const std::vector<double>& a2,
                                            double dt_bond, StepRecord& rec) {
  const int n = int(s.p.size());
  const bool share = s.share.active;
  const int N = Domain(s, group_).n_global();  // particles of the whole sample (the plate is node N)
  const auto t0 = std::chrono::steady_clock::now();
  asm_.set_skin(ctl_.pattern_skin * s.mean_radius());
  // With K·x from the contacts' blocks, the assembled K only builds the preconditioner, and it
  // leaves out the plate's couplings to its particles: GAMG's smoothed prolongator would spread
  // the plate's row (one row coupled to every particle under it) over the aggregates below it,
  // adding a dense block to the first coarse operator, all on the plate's rank (bench/RESULTS.md).
  // The residual check below then uses the contacts' blocks too.
  BorderCorrection* border = solver_->capability<BorderCorrection>();
  const bool decouple = border && s.box.top == TopMode::Plate;
  if (decouple != asm_.decouple_plate()) asm_.set_decouple_plate(decouple);
  if (border) border->set_border_dof(decouple ? 3 * N + 2 : -1);  // the plate's vertical velocity
  asm_.prepare(s, net, [this] { solver_->release(); });
  // The generic loop over the run's law, compiled for it (one dispatch per assembly).
  double fmax = law_.visit([&](const auto& table) {
    return assemble_law(
        asm_, net, [&](std::size_t c) -> const auto& { return law_of(table, s, net, c); },
        [&](std::size_t c) { return law_input(net, c, contact_geometry(s, net, c), a2[c], dt_bond); }, F_);
  });
  fmax = group_.max(fmax);
  CsrMatrix& K = asm_.matrix();
  F_unpinned_ = F_;
  ns_ = share ? analyze_null_space(s, net, s.box.top == TopMode::Plate, law_.any_plane_shear(), group_)
              : analyze_null_space(n, net, s.box.top == TopMode::Plate, law_.any_plane_shear());
  label_rounds_max_ = std::max(label_rounds_max_, ns_.label_rounds);
  const double pinned_diag = apply_pinning(ns_, K, asm_.pattern(), F_, &pinned_entries_, group_);
  ContactOperator& op = asm_.contact_operator();
  OperatorInput* matrix_free = solver_->capability<OperatorInput>();
  if (matrix_free) op.set_pinning(ns_.pinned_dofs, pinned_diag);
  faults_.system(s.step + 1, s, K, &F_);
  // A particle with nothing holding it that the null-space handling did not pin: the system is
  // singular whatever the backend (CHOLMOD would stop at it; CG would leave it anywhere).
  if (std::vector<std::int64_t> loose = group_.all_of(unsupported_particles(s, K, asm_.pattern())); !loose.empty()) {
    std::ostringstream os;
    os << "step " << s.step + 1 << ": singular system: nothing holds particle";
    for (auto id : loose) os << " " << id;
    os << " (zero or negative diagonal of K after the null-space handling)";
    throw NumericalFault(FaultKind::Singular, s.step + 1, loose, -1, os.str());
  }
  rec.isolated = ns_.isolated_particles;
  rec.floating = ns_.floating_clusters;
  rec.t_assembly = seconds_since(t0);
  return fmax;
}

StepRecord QuasiStaticSinterer::solve_at(const Sample& s, const ContactNetwork& net,
                                         const std::vector<double>& a2, Eigen::VectorXd& V, double dt_bond) {
  StepRecord rec;
  const int n = int(s.p.size());
  const Domain dom(s, group_);
  const bool share = s.share.active;
  const int N = dom.n_global();  // particles of the whole sample (the plate is node N)
  const double fmax = assemble_system(s, net, a2, dt_bond, rec);
  CsrMatrix& K = asm_.matrix();
  auto t0 = std::chrono::steady_clock::now();
  // Node coordinates, for backends that build rigid-body modes (before the matrix): all nodes, or
  // a share's rows (its own particles, and the plate on the last rank).
  const int own = dom.n_owned();
  const bool plate_here = !share || K.rows() > 3 * own;
  xyz_.resize(share ? K.rows() : 3 * (N + 1));
  for (int a = 0; a < own; ++a) xyz_.segment<3>(3 * a) = s.p.x[std::size_t(a)];
  if (plate_here) xyz_.tail(3) = Vec3(0.5 * s.box.lx, 0.5 * s.box.ly, s.box.top_z);
  if (auto* c = solver_->capability<CoordinateHint>()) c->set_coordinates(xyz_);
  if (auto* m = solver_->capability<OperatorInput>()) m->set_operator(&asm_.contact_operator());
  solver_->set_matrix(K);
  OrderingHint* hint = solver_->capability<OrderingHint>();
  if (hint && ctl_.ordering_skin > 0)  // the pairs that may bond soon, for orderings that should outlive new contacts
    hint->set_ordering_hint(
        [&s, skin = ctl_.ordering_skin * s.mean_radius()](std::vector<std::pair<int, int>>& e) { near_pairs(s, skin, e); });
  // The solver's vector: V itself for a whole sample; for a share, Vown_, the rows of K held here
  // (its own particles, and the plate on the last rank), taken from V as the initial guess.
  if (V.size() != 3 * Eigen::Index(n + 1)) V.setZero(3 * (n + 1));
  Eigen::VectorXd& Vs = share ? Vown_ : V;
  if (share) {
    Vown_.resize(K.rows());
    Vown_.head(3 * own) = V.head(3 * own);
    if (plate_here) Vown_.tail(3) = V.tail(3);
    for (int d : ns_.pinned_dofs)
      if (d >= K.row0 && d < K.row0 + K.rows()) Vown_[d - K.row0] = 0.0;
  } else {
    for (int d : ns_.pinned_dofs) V[d] = 0.0;
  }
  SolveReport sr;
  try {
    sr = solver_->solve(F_, Vs);
  } catch (const NumericalFault& f) {
    if (hint) hint->set_ordering_hint(nullptr);
    throw located(s, K, asm_.pattern(), f, group_);
  }
  if (hint) hint->set_ordering_hint(nullptr);  // it refers to s
  if (share) {  // the rank's own velocities, then its ghosts' (and the plate's) from their owners
    V.head(3 * own) = Vown_.head(3 * own);
    if (plate_here) V.tail(3) = Vown_.tail(3);
    ghosts_.prepare(s, group_);
    ghosts_.fill(V, group_);
  }
  faults_.solution(s.step + 1, s, V);
  check_on_every_rank(state_group(s), s.step + 1, [&] { check_finite(s, V, s.step + 1, "velocity"); });
  rec.iterations = sr.iterations;
  rec.factorizations = sr.factorized ? 1 : 0;
  if (share) remove_null_modes(ns_, s, V, group_);
  else remove_null_modes(ns_, n, V);
  rec.t_solve = seconds_since(t0);

  check_equilibrium(s, V, fmax, sr, rec);
  return rec;
}

void QuasiStaticSinterer::check_equilibrium(const Sample& s, const Eigen::VectorXd& V, double fmax,
                                            const SolveReport& sr, StepRecord& rec) {
  const bool share = s.share.active;
  const CsrMatrix& K = asm_.matrix();
  // Force equilibrium of the unpinned system: r = F − K V (of the rows held here).
  if (share) {  // from the contacts' blocks, on the operator's local vector of V
    share_product(asm_.contact_operator(), s, V, xo_, yo_);
    r_ = F_unpinned_ - yo_.head(K.rows());
  } else if (asm_.decouple_plate()) {  // K lacks the plate's couplings; the contacts' blocks have them
    const ContactOperator& op = asm_.contact_operator();
    const double* x = V.data();  // serial: the operator's numbering is V's
    if (!group_.serial()) {      // the whole V on every rank: its owned nodes, then its ghosts
      xo_.resize(op.n_dofs());
      op.gather(V.data(), xo_.data());
      x = xo_.data();
    }
    yo_.resize(op.n_dofs());
    op.multiply(x, yo_.data(), false);
    r_ = F_unpinned_.segment(K.row0, K.rows()) - yo_.head(K.rows());
  } else {
    CsrMatrix& Km = asm_.matrix();
    swap_entries(Km, pinned_entries_);  // the unpinned K, then pinned again
    Km.multiply(V, r_);
    swap_entries(Km, pinned_entries_);
    r_ = F_unpinned_.segment(K.row0, K.rows()) - r_;
  }
  long worst = 0;
  const double rmax = group_.max_abs(r_, K.row0, worst);
  rec.residual = fmax > 0 ? rmax / fmax : rmax;
  if (!(std::isfinite(rec.residual) && rec.residual <= ctl_.equilibrium_tol)) {
    std::ostringstream os;
    os << "step " << s.step + 1 << ": force equilibrium not reached: max residual " << rec.residual
       << " of the largest sintering force " << fmax << " N (tolerance " << ctl_.equilibrium_tol << "), at "
       << describe_dof(s, long(worst)) << "; solver " << solver_->name() << ", " << sr.iterations
       << " iterations, relative residual " << sr.residual;
    std::vector<std::int64_t> ids;
    if (const std::int64_t id = particle_id(s, worst / 3); id >= 0) ids.push_back(id);
    throw NumericalFault(FaultKind::Equilibrium, s.step + 1, ids, -1, os.str(), long(worst));
  }
}

namespace {
void accumulate(StepRecord& total, const StepRecord& r) {
  total.iterations += r.iterations;
  total.factorizations += r.factorizations;
  total.residual = std::max(total.residual, r.residual);
  total.t_assembly += r.t_assembly;
  total.t_solve += r.t_solve;
  total.isolated = r.isolated;
  total.solves += 1;
  total.floating = r.floating;
}
}  // namespace

template <class Solve>
double QuasiStaticSinterer::solve_with_retries(const Sample& s, const ContactNetwork& net, double dt,
                                               const Eigen::VectorXd& V, StepRecord& rec, double& ratio,
                                               Solve&& solve) {
  for (int attempt = 0;; ++attempt) {
    solve(dt);
    if (ctl_.fixed_dt > 0) return dt;
    double bond_ratio = 0.0;
    ratio = step_error_ratio(s, net, V, dt, law_, ctl_, &rec.displacement_ratio, &bond_ratio, group_);
    rec.error_ratio = ratio;
    // The displacement limit is a target for the step proposal; a step is redone only when it
    // overshoots it by more than displacement_slack (the bond-growth error must be <= 1).
    const bool accept = bond_ratio <= 1.0 && rec.displacement_ratio <= ctl_.displacement_slack;
    if (accept || attempt >= ctl_.max_retries) return dt;
    dt *= std::max(0.1, 0.9 / ratio);
  }
}

StepRecord QuasiStaticSinterer::step(Sample& s, ContactNetwork& net, double dt_cap) {
  // On a fault the sample is as the step found it; drop the contacts the step added too, so the
  // state left behind is exactly the last good one.
  const std::size_t contacts_at_start = net.size();
  try {
    return advance(s, net, dt_cap);
  } catch (const NumericalError&) {
    net.truncate(contacts_at_start);
    throw;
  }
}

StepRecord QuasiStaticSinterer::advance(Sample& s, ContactNetwork& net, double dt_cap) {
  auto t0 = std::chrono::steady_clock::now();
  StepRecord rec;
  refresh_ghosts_if_moved(s, net);
  rec.new_contacts = update_contacts(s, net);
  rec.t_contacts = seconds_since(t0);
  const bool local = ctl_.bond_integration == BondIntegration::LocalExact;
  const bool fixed = ctl_.fixed_dt > 0;
  double dt = 0.0, ratio = 0.0;
  const int ndof = 3 * (int(s.p.size()) + 1);
  if (ctl_.integrator == Integrator::LaggedMidpoint && local && V_.size() == ndof && dt_next_ > 0) {
    // Midpoint whose predictor is the previous step's velocity field (no predictor solve): the
    // mid-step geometry is off by O(dt²), so the step stays second order with one solve.
    dt = fixed ? ctl_.fixed_dt : dt_next_;
    if (dt_cap > 0) dt = std::min(dt, dt_cap);
    V_half_ = V_;
    const std::size_t n_start = net.size();
    const int formed_at_start = rec.new_contacts;
    dt = solve_with_retries(s, net, dt, V_half_, rec, ratio, [&](double d) {
      half_ = s;
      move_geometry(half_, net, law_, V_, 0.5 * d, a2_half_, h_half_);
      if (ctl_.midstep_contacts) {  // contacts that touch at mid-step act over the whole step
        net.truncate(n_start);      // (those of a rejected, longer attempt are dropped)
        rec.new_contacts = formed_at_start + update_contacts(half_, net);
      }
      accumulate(rec, solve_at(half_, net, net.a2, V_half_, d));
    });
    return finish_step(s, net, V_half_, dt, ratio, rec);
  }
  if (local) {
    // The viscosities depend on dt: propose dt, solve, check a posteriori, shrink if needed.
    dt = fixed ? ctl_.fixed_dt : dt_next_;
    if (dt <= 0) {
      accumulate(rec, solve_at(s, net, net.a2, V_, 0.0));
      dt = accuracy_dt(s, net, law_, V_, ctl_, 0.0, group_);
    }
    if (dt_cap > 0) dt = std::min(dt, dt_cap);
    dt = solve_with_retries(s, net, dt, V_, rec, ratio,
                            [&](double d) { accumulate(rec, solve_at(s, net, net.a2, V_, d)); });
  } else {
    accumulate(rec, solve_at(s, net, net.a2, V_, 0.0));
    dt = fixed ? ctl_.fixed_dt : accuracy_dt(s, net, law_, V_, ctl_, dt_next_, group_);
    if (dt_cap > 0) dt = std::min(dt, dt_cap);
  }
  const Eigen::VectorXd* Vuse = &V_;
  if (ctl_.integrator != Integrator::Euler) {  // midpoint, or the first step of lagged midpoint
    half_ = s;
    move_geometry(half_, net, law_, V_, 0.5 * dt, a2_half_, h_half_);
    V_half_ = V_;
    if (ctl_.midstep_contacts) rec.new_contacts += update_contacts(half_, net);
    // Corrector at the mid-step geometry; local-exact keeps the step-averaged bond of the start.
    if (local) accumulate(rec, solve_at(half_, net, net.a2, V_half_, dt));
    else accumulate(rec, solve_at(half_, net, a2_half_, V_half_, 0.0));
    Vuse = &V_half_;
  }
  return finish_step(s, net, *Vuse, dt, ratio, rec);
}

StepRecord QuasiStaticSinterer::finish_step(Sample& s, ContactNetwork& net, const Eigen::VectorXd& V, double dt,
                                            double ratio, StepRecord& rec) {
  const long step = s.step + 1;
  x_before_ = s.p.x;
  const double top_before = s.box.top_z;
  try {
    move_geometry(s, net, law_, V, dt, a2_new_, h_new_);
    faults_.centres(step, s.p.x, stage_domain(s));
    faults_.bond_radii(step, net, a2_new_);
    check_on_every_rank(state_group(s), step, [&] {
      check_in_domain(s, nullptr, 0.0, stage_domain(s), step, &x_before_);
      check_bond_radii(s, net, a2_new_, step);
    });
  } catch (const NumericalError&) {
    s.p.x.swap(x_before_);
    s.box.top_z = top_before;
    throw;
  }
  net.a2.swap(a2_new_);
  net.h.swap(h_new_);
  if (&V != &V_) V_ = V;
  s.time += dt;
  ++s.step;
  rec.dt = dt;
  dt_next_ = ctl_.growth * dt;
  if (ctl_.bond_integration == BondIntegration::LocalExact && ctl_.fixed_dt <= 0 && ratio > 0) {
    // Far below every accuracy limit (a start from a tiny first step), grow faster than `growth`.
    const double cap = ratio < ctl_.fast_growth_ratio ? ctl_.fast_growth : ctl_.growth;
    dt_next_ = std::min(cap * dt, 0.9 * dt / ratio);
  }
  return rec;
}

}  // namespace sinter
