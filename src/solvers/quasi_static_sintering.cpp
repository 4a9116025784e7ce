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

double indentation_rate(const ContactNetwork& net, std::size_t c, const ContactGeometry& g,
                        const Eigen::VectorXd& V, int n) {
  const Vec3 vi = V.segment<3>(3 * net.i[c]);
  Vec3 vj = Vec3::Zero();
  if (net.kind[c] == ContactKind::Pair) vj = V.segment<3>(3 * net.j[c]);
  else if (net.kind[c] == ContactKind::Top) vj = Vec3(0, 0, V[3 * n + 2]);
  return -g.n.dot(vj - vi);
}

QuasiStaticSinterer::QuasiStaticSinterer(const SinteringLaw& law, const StepControl& ctl,
                                         std::unique_ptr<LinearSolver> solver)
    : law_(law), ctl_(ctl), solver_(std::move(solver)) {
  SINTER_VERIFY(ctl.max_dh > 0 && ctl.max_displacement > 0 && ctl.growth >= 1.0 && ctl.h_floor > 0,
                InputError, "time-step control: max_dh, max_displacement, h_floor must be > 0 and growth >= 1");
}

int QuasiStaticSinterer::update_contacts(const Sample& s, ContactNetwork& net) {
  const InitialBond rule = ctl_.initial_bond;
  return add_new_contacts(s, net, det_, [rule](const ContactGeometry& g, bool) {
    return initial_bond_radius2(rule, g.r_star, g.h);
  });
}

StepRecord QuasiStaticSinterer::solve_at(const Sample& s, const ContactNetwork& net,
                                         const std::vector<double>& a2, Eigen::VectorXd& V) {
  StepRecord rec;
  const int n = int(s.p.size());
  auto t0 = std::chrono::steady_clock::now();
  asm_.prepare(n, net);
  double fmax = 0.0;
  asm_.assemble(
      net,
      [&](std::size_t c) {
        const ContactGeometry g = contact_geometry(s, net, c);
        const bool plane = net.kind[c] != ContactKind::Pair;
        const SinteringContactTerms t = law_.evaluate(a2[c], g.r_star, plane);
        fmax = std::max(fmax, t.f_s);
        return ContactBlock{t.block(g.n), t.f_s * g.n};
      },
      F_);
  CsrMatrix& K = asm_.matrix();
  K_unpinned_ = K.val;
  Eigen::VectorXd F0 = F_;
  ns_ = analyze_null_space(n, net, s.box.top == TopMode::Plate);
  apply_pinning(ns_, K, F_);
  rec.isolated = ns_.isolated_particles;
  rec.floating = ns_.floating_clusters;
  rec.t_assembly = seconds_since(t0);

  t0 = std::chrono::steady_clock::now();
  solver_->set_matrix(K);
  if (solver_->name().rfind("petsc", 0) == 0) {
    Eigen::VectorXd xyz(3 * (n + 1));
    for (int a = 0; a < n; ++a) xyz.segment<3>(3 * a) = s.p.x[a];
    xyz.segment<3>(3 * n) = Vec3(0.5 * s.box.lx, 0.5 * s.box.ly, s.box.top_z);
    solver_->set_coordinates(xyz);
  }
  if (V.size() != K.n) V.setZero(K.n);
  for (int d : ns_.pinned_dofs) V[d] = 0.0;
  const SolveReport sr = solver_->solve(F_, V);
  rec.iterations = sr.iterations;
  rec.factorizations = sr.factorized ? 1 : 0;
  remove_null_modes(ns_, n, V);
  rec.t_solve = seconds_since(t0);

  // Force equilibrium of the unpinned system: r = F − K V.
  std::swap(K.val, K_unpinned_);
  K.multiply(V, r_);
  std::swap(K.val, K_unpinned_);
  double rmax = (F0 - r_).lpNorm<Eigen::Infinity>();
  rec.residual = fmax > 0 ? rmax / fmax : rmax;
  SINTER_VERIFY(std::isfinite(rec.residual) && rec.residual <= ctl_.equilibrium_tol, NumericalError,
                "force equilibrium not reached at step " << s.step << ": max residual " << rec.residual
                                                         << " of the largest sintering force (tolerance "
                                                         << ctl_.equilibrium_tol << ")");
  return rec;
}

double QuasiStaticSinterer::choose_dt(const Sample& s, const ContactNetwork& net, const Eigen::VectorXd& V) const {
  const int n = int(s.p.size());
  double dt = std::numeric_limits<double>::infinity();
  for (std::size_t c = 0; c < net.size(); ++c) {
    const ContactGeometry g = contact_geometry(s, net, c);
    const double rate = std::abs(indentation_rate(net, c, g, V, n));
    const double scale = std::max(std::abs(g.h), ctl_.h_floor * g.r_star);
    if (rate > 0) dt = std::min(dt, ctl_.max_dh * scale / rate);
  }
  double vmax = 0.0;
  for (int a = 0; a < n; ++a) vmax = std::max(vmax, V.segment<3>(3 * a).norm());
  if (vmax > 0) dt = std::min(dt, ctl_.max_displacement * s.mean_radius() / vmax);
  if (ctl_.dt_max > 0) dt = std::min(dt, ctl_.dt_max);
  if (dt_next_ > 0) dt = std::min(dt, dt_next_);
  SINTER_VERIFY(std::isfinite(dt) && dt > 0, NumericalError,
                "no finite time step at step " << s.step << ": nothing moves (no bonded contacts?)");
  return dt;
}

void QuasiStaticSinterer::move(Sample& s, const ContactNetwork& net, const Eigen::VectorXd& V, double dt,
                               std::vector<double>& a2, std::vector<double>& h) const {
  const int n = int(s.p.size());
  for (int a = 0; a < n; ++a) s.p.x[a] += dt * V.segment<3>(3 * a);
  s.box.top_z += dt * V[3 * n + 2];
  a2.resize(net.size());
  h.resize(net.size());
  for (std::size_t c = 0; c < net.size(); ++c) {
    const ContactGeometry g = contact_geometry(s, net, c);
    a2[c] = coble_bond_radius2(net.a2[c], g.r_star, g.h - net.h[c]);
    h[c] = g.h;
  }
}

StepRecord QuasiStaticSinterer::step(Sample& s, ContactNetwork& net, double dt_cap) {
  auto t0 = std::chrono::steady_clock::now();
  const int added = update_contacts(s, net);
  const double t_contacts = seconds_since(t0);
  StepRecord rec = solve_velocities(s, net, V_);
  rec.new_contacts = added;
  rec.t_contacts = t_contacts;
  double dt = ctl_.fixed_dt > 0 ? ctl_.fixed_dt : choose_dt(s, net, V_);
  if (dt_cap > 0) dt = std::min(dt, dt_cap);
  const Eigen::VectorXd* Vuse = &V_;
  if (ctl_.integrator == Integrator::Midpoint) {
    half_ = s;
    move(half_, net, V_, 0.5 * dt, a2_half_, h_half_);
    V_half_ = V_;
    const StepRecord r2 = solve_at(half_, net, a2_half_, V_half_);
    rec.iterations += r2.iterations;
    rec.factorizations += r2.factorizations;
    rec.residual = std::max(rec.residual, r2.residual);
    rec.t_assembly += r2.t_assembly;
    rec.t_solve += r2.t_solve;
    Vuse = &V_half_;
  }
  move(s, net, *Vuse, dt, a2_new_, h_new_);
  net.a2.swap(a2_new_);
  net.h.swap(h_new_);
  if (Vuse != &V_) V_ = *Vuse;
  s.time += dt;
  ++s.step;
  rec.dt = dt;
  dt_next_ = ctl_.growth * dt;
  return rec;
}

}  // namespace sinter
