#include "solvers/quasi_static_sintering.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "core/error.hpp"

namespace sinter {

namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

QuasiStaticSinterer::QuasiStaticSinterer(const SinteringLaws& law, const StepControl& ctl,
                                         std::unique_ptr<LinearSolver> solver)
    : law_(law), ctl_(ctl), solver_(std::move(solver)) {
  SINTER_VERIFY(ctl.max_dh > 0 && ctl.max_displacement > 0 && ctl.growth >= 1.0 && ctl.h_floor > 0,
                InputError, "time-step control: max_dh, max_displacement, h_floor must be > 0 and growth >= 1");
}

int QuasiStaticSinterer::update_contacts(const Sample& s, ContactNetwork& net) {
  return form_new_bonds(s, net, det_, ctl_.initial_bond);
}

StepRecord QuasiStaticSinterer::solve_at(const Sample& s, const ContactNetwork& net,
                                         const std::vector<double>& a2, Eigen::VectorXd& V, double dt_bond) {
  StepRecord rec;
  const int n = int(s.p.size());
  auto t0 = std::chrono::steady_clock::now();
  asm_.set_skin(ctl_.pattern_skin * s.mean_radius());
  asm_.prepare(s, net);
  double fmax = 0.0;
  asm_.assemble(
      net,
      [&](std::size_t c) {
        const ContactGeometry g = contact_geometry(s, net, c);
        const bool plane = net.kind[c] != ContactKind::Pair;
        const SinteringContactTerms t = law_of(law_, s, net, c).evaluate_over_step(a2[c], g.r_star, plane, dt_bond);
        fmax = std::max(fmax, t.f_s);
        return ContactBlock{t.block(g.n), t.f_s * g.n};
      },
      F_);
  CsrMatrix& K = asm_.matrix();
  K_unpinned_ = K.val;
  F_unpinned_ = F_;
  ns_ = analyze_null_space(n, net, s.box.top == TopMode::Plate, law_.any_plane_shear());
  apply_pinning(ns_, K, F_);
  rec.isolated = ns_.isolated_particles;
  rec.floating = ns_.floating_clusters;
  rec.t_assembly = seconds_since(t0);

  t0 = std::chrono::steady_clock::now();
  solver_->set_matrix(K);
  xyz_.resize(3 * (n + 1));  // node coordinates, for backends that build rigid-body modes
  for (int a = 0; a < n; ++a) xyz_.segment<3>(3 * a) = s.p.x[a];
  xyz_.segment<3>(3 * n) = Vec3(0.5 * s.box.lx, 0.5 * s.box.ly, s.box.top_z);
  solver_->set_coordinates(xyz_);
  if (ctl_.ordering_skin > 0)  // the pairs that may bond soon, for orderings that should outlive new contacts
    solver_->set_ordering_hint(
        [&s, skin = ctl_.ordering_skin * s.mean_radius()](std::vector<std::pair<int, int>>& e) { near_pairs(s, skin, e); });
  if (V.size() != K.n) V.setZero(K.n);
  for (int d : ns_.pinned_dofs) V[d] = 0.0;
  const SolveReport sr = solver_->solve(F_, V);
  solver_->set_ordering_hint(nullptr);  // it refers to s
  rec.iterations = sr.iterations;
  rec.factorizations = sr.factorized ? 1 : 0;
  remove_null_modes(ns_, n, V);
  rec.t_solve = seconds_since(t0);

  // Force equilibrium of the unpinned system: r = F − K V.
  std::swap(K.val, K_unpinned_);
  K.multiply(V, r_);
  std::swap(K.val, K_unpinned_);
  double rmax = (F_unpinned_ - r_).lpNorm<Eigen::Infinity>();
  rec.residual = fmax > 0 ? rmax / fmax : rmax;
  SINTER_VERIFY(std::isfinite(rec.residual) && rec.residual <= ctl_.equilibrium_tol, NumericalError,
                "force equilibrium not reached at step " << s.step << ": max residual " << rec.residual
                                                         << " of the largest sintering force (tolerance "
                                                         << ctl_.equilibrium_tol << ")");
  return rec;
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
    ratio = step_error_ratio(s, net, V, dt, law_, ctl_, &rec.displacement_ratio, &bond_ratio);
    rec.error_ratio = ratio;
    // The displacement limit is a target for the step proposal; a step is redone only when it
    // overshoots it by more than displacement_slack (the bond-growth error must be <= 1).
    const bool accept = bond_ratio <= 1.0 && rec.displacement_ratio <= ctl_.displacement_slack;
    if (accept || attempt >= ctl_.max_retries) return dt;
    dt *= std::max(0.1, 0.9 / ratio);
  }
}

StepRecord QuasiStaticSinterer::step(Sample& s, ContactNetwork& net, double dt_cap) {
  auto t0 = std::chrono::steady_clock::now();
  StepRecord rec;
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
      move_geometry(half_, net, V_, 0.5 * d, a2_half_, h_half_);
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
      dt = accuracy_dt(s, net, V_, ctl_, 0.0);
    }
    if (dt_cap > 0) dt = std::min(dt, dt_cap);
    dt = solve_with_retries(s, net, dt, V_, rec, ratio,
                            [&](double d) { accumulate(rec, solve_at(s, net, net.a2, V_, d)); });
  } else {
    accumulate(rec, solve_at(s, net, net.a2, V_, 0.0));
    dt = fixed ? ctl_.fixed_dt : accuracy_dt(s, net, V_, ctl_, dt_next_);
    if (dt_cap > 0) dt = std::min(dt, dt_cap);
  }
  const Eigen::VectorXd* Vuse = &V_;
  if (ctl_.integrator != Integrator::Euler) {  // midpoint, or the first step of lagged midpoint
    half_ = s;
    move_geometry(half_, net, V_, 0.5 * dt, a2_half_, h_half_);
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
  move_geometry(s, net, V, dt, a2_new_, h_new_);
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
