#include "solvers/reduction.hpp"

#include <algorithm>
#include <array>
#include <map>
#include <sstream>
#include <chrono>
#include <cmath>
#include <numeric>

#include "assembly/cell_list.hpp"
#include "assembly/null_space.hpp"
#include "core/error.hpp"

namespace sinter {

namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

ElasticParams bond_params(const Material& a, const Material& b) {
  const Material& weak = a.elastic.youngs_modulus <= b.elastic.youngs_modulus ? a : b;
  ElasticParams p;
  p.youngs_modulus = weak.elastic.youngs_modulus;
  p.poisson = weak.elastic.poisson;
  p.strength = std::min(a.elastic.strength, b.elastic.strength);
  return p;
}

double Reducer::radius_factor(double dv) { return std::cbrt(1.0 - dv); }

Reducer::Reducer(const Sample& s, const ContactNetwork& net, const MaterialTable& mats, const ReductionSettings& set,
                 std::unique_ptr<LinearSolver> solver, const ProcessGroup& group)
    : s_(s), set_(set), solver_(std::move(solver)), group_(group) {
  asm_.set_group(group_);
  share_ = s_.share.active;
  SINTER_VERIFY(!share_ || !group_.serial(), std::logic_error, "reduction: a share of a sample on one process");
  asm_.set_record_operator(share_);  // a share's K·dx from local vectors (the adaptive forcing term)
  SINTER_VERIFY(set_.material >= 0 && std::size_t(set_.material) < mats.size(), InputError,
                "reduction: the reducing material is not in the material table");
  s_.box.top = TopMode::Free;  // no substrate, no plate: all boundaries free (docs/physics.md §6)
  s_.box.periodic_xy = false;
  s_.box.bottom_free = true;
  domain_ = free_domain(s_, group_);
  const int n = int(s_.p.size());
  r0_ = s_.p.radius;
  id_ = s_.p.id;
  reducing_.assign(std::size_t(n), 0);
  for (int k = 0; k < n; ++k) reducing_[std::size_t(k)] = s_.p.material[std::size_t(k)] == set_.material;
  mean_radius_ = s_.mean_radius();
  const std::size_t nm = mats.size();
  std::vector<int> law_of(nm * nm, -1);
  double e_min = std::numeric_limits<double>::infinity();
  for (std::size_t m = 0; m < nm; ++m) mat_params_.push_back(mats.items[m].elastic);
  for (std::size_t c = 0; c < net.size(); ++c) {
    if (net.kind[c] != ContactKind::Pair) continue;  // plane bonds: no substrate in reduction
    Bond b{};
    b.i = net.i[c];
    b.j = net.j[c];
    const Vec3 d = s_.p.x[std::size_t(b.j)] - s_.p.x[std::size_t(b.i)];
    const double l = d.norm(), ri = r0_[std::size_t(b.i)], rj = r0_[std::size_t(b.j)];
    SINTER_VERIFY(l > 0 && net.a2[c] > 0, InputError,
                  "reduction: bond " << c << " between particles " << id_[std::size_t(b.i)] << " and "
                                     << id_[std::size_t(b.j)] << " has zero length or bond radius");
    b.ci = (l * l + ri * ri - rj * rj) / (2 * l);  // radical plane: the neck plane of the pair
    b.cj = l - b.ci;
    b.n0 = d / l;
    b.a0 = std::sqrt(net.a2[c]);
    const std::size_t mi = std::size_t(s_.p.material[std::size_t(b.i)]), mj = std::size_t(s_.p.material[std::size_t(b.j)]);
    int& law = law_of[mi * nm + mj];
    if (law < 0) {
      const ElasticParams p = bond_params(mats.items[mi], mats.items[mj]);
      laws_.emplace_back(p);
      law = law_of[mj * nm + mi] = int(laws_.size() - 1);
      e_min = std::min(e_min, p.youngs_modulus);
    }
    b.law = law;
    b.hertz = HertzLaw(hertz_modulus(mats.items[mi].elastic, mats.items[mj].elastic));
    bonds_.push_back(b);
  }
  e_min = group_.min(e_min);  // a share: the softest bond of the whole sample
  if (!std::isfinite(e_min))
    for (const auto& p : mat_params_) e_min = std::min(e_min, p.youngs_modulus);
  force_scale_ = e_min * mean_radius_ * mean_radius_;
  for (const Bond& b : bonds_) active_.add(ContactKind::Pair, b.i, b.j, 0.0, 0.0);
  asm_.set_skin(0.05 * mean_radius_);
  if (share_) x_fetched_.assign(s_.p.x.begin(), s_.p.x.begin() + s_.share.n_owned);
}

bool Reducer::counts_here(int i, int j) const {
  if (!share_) return group_.owned_nodes(int(s_.p.size()) + 1).contains(i);
  return sinter::counts_here(s_, i, j);
}

void Reducer::set_radii() {
  for (std::size_t k = 0; k < s_.p.size(); ++k) s_.p.radius[k] = factor(int(k)) * r0_[k];
  // A share keeps the whole sample's mean and largest radius (the analysis's voxels and margins).
  if (share_) set_whole_radii(s_, group_);
}

void Reducer::zero_pinned_rows(Eigen::VectorXd& rows) const {
  if (!share_) {
    for (int d : pinned_) rows[d] = 0.0;
    return;
  }
  const CsrMatrix& K = asm_.matrix();
  for (int d : pinned_)
    if (d >= K.row0 && d < K.row0 + K.rows()) rows[d - K.row0] = 0.0;
}

double Reducer::contact_entry(const std::vector<Vec3>& x, std::size_t c, ContactBlock* blk) const {
  const std::size_t nb = bonds_.size();
  const std::vector<double>& r = s_.p.radius;
  if (blk) {
    blk->C.setZero();
    blk->f.setZero();
  }
  // A Hertz contact of pair (i, j) at contact distance D (m).
  auto hertz = [&](int i, int j, double D, const HertzLaw& law) {
    if (loose_[std::size_t(i)] || loose_[std::size_t(j)]) return 0.0;  // loose particles do not push (docs)
    const Vec3 d = x[std::size_t(j)] - x[std::size_t(i)];
    const double l = d.norm();
    ContactInput in;
    in.h = D - l;
    if (in.h <= 0.0) return 0.0;
    const double ri = r[std::size_t(i)], rj = r[std::size_t(j)];
    in.r_star = ri * rj / (ri + rj);
    in.n = d / l;
    const ContactResponse cr = law.respond(in);
    if (blk) *blk = ContactBlock{cr.C, cr.f};
    return cr.energy;
  };
  if (c < nb) {
    const Bond& b = bonds_[c];
    if (b.broken) return hertz(b.i, b.j, rest_length(b), b.hertz);
    ElasticBondInput in;
    in.a = bond_radius(b);
    in.length = rest_length(b);
    in.n0 = b.n0;
    in.d = x[std::size_t(b.j)] - x[std::size_t(b.i)];
    const ContactResponse cr = laws_[std::size_t(b.law)].respond(in);
    if (blk) *blk = ContactBlock{cr.C, cr.f};
    return cr.energy;
  }
  const Contact& k = contacts_[c - nb];
  return hertz(k.i, k.j, r[std::size_t(k.i)] + r[std::size_t(k.j)], k.hertz);
}

double Reducer::evaluate(const std::vector<Vec3>& x, bool assemble, Eigen::VectorXd* R) {
  double W = 0.0;
  const auto entry = [&](std::size_t c, ContactBlock* blk) { return contact_entry(x, c, blk); };
  // On several processes each contact's energy is counted by one rank (counts_here: the owner of its
  // particle i, or for a share of the one with the lower global node; the assembly evaluates a
  // contact between two ranks on both), and the parts are summed.
  const NodeRange own = group_.owned_nodes(int(s_.p.size()) + 1);
  const auto counted = [&](std::size_t c) {
    return share_ ? counts_here(active_.i[c], active_.j[c]) : own.contains(active_.i[c]);
  };
  if (!assemble) {
    for (std::size_t c = 0; c < active_.size(); ++c)
      if (counted(c)) W += entry(c, nullptr);
    return group_.sum(W);
  }
  asm_.prepare(s_, active_, [this] { solver_->release(); });
  asm_.assemble(
      active_,
      [&](std::size_t c) {
        ContactBlock blk;
        const double w = entry(c, &blk);
        if (counted(c)) W += w;
        return blk;
      },
      *R);
  return group_.sum(W);
}

bool Reducer::newton_direction(IncrementRecord& rec, double eta) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::size_t n = s_.p.size();
  const CsrMatrix& K = asm_.matrix();
  solver_->set_rtol(eta);
  // Node coordinates (rigid-body modes for AMG), the plate node last: all nodes, or a share's rows
  // (its own particles, and the plate on the last rank).
  const std::size_t own = share_ ? std::size_t(s_.share.n_owned) : n;
  const bool plate_here = !share_ || K.rows() > 3 * Eigen::Index(own);
  xyz_.resize(share_ ? K.rows() : 3 * Eigen::Index(n + 1));
  for (std::size_t k = 0; k < own; ++k) xyz_.segment<3>(3 * Eigen::Index(k)) = s_.p.x[k];
  if (plate_here) xyz_.tail(3).setZero();
  if (auto* c = solver_->capability<CoordinateHint>())
    c->set_coordinates(xyz_);  // before the matrix: the backend builds its near-null space there
  solver_->set_matrix(asm_.matrix());
  OrderingHint* hint = solver_->capability<OrderingHint>();
  if (hint && !share_)
    hint->set_ordering_hint(
        [this](std::vector<std::pair<int, int>>& e) { near_pairs(s_, 0.05 * mean_radius_, e); });
  dx_.setZero(share_ ? 3 * Eigen::Index(n + 1) : R_.size());
  dxo_.setZero(share_ ? R_.size() : 0);
  SolveReport sr;
  try {
    sr = solver_->solve(R_, share_ ? dxo_ : dx_);
  } catch (const NumericalError& e) {
    if (hint) hint->set_ordering_hint(nullptr);
    rec.t_solve += seconds_since(t0);
    last_failure_ = e.what();
    if (auto* f = dynamic_cast<const NumericalFault*>(&e); f && f->dof >= 0)
      last_failure_ += " (unknown " + std::to_string(f->dof) + ": " + describe_dof(s_, f->dof) + ")";
    return false;  // e.g. a tangent that is not positive definite: cut the increment back
  }
  if (hint) hint->set_ordering_hint(nullptr);
  if (share_) {  // the rank's own displacements, then its ghosts' from their owners
    zero_pinned_rows(dxo_);
    dx_.head(3 * Eigen::Index(own)) = dxo_.head(3 * Eigen::Index(own));
    if (plate_here) dx_.tail(3) = dxo_.tail(3);
    ghosts_.prepare(s_, group_);
    ghosts_.fill(dx_, group_);
  }
  if (sr.factorized) ++rec.factorizations;
  rec.t_solve += seconds_since(t0);
  return true;
}

bool Reducer::line_search(double W, double slope, double& alpha) {
  const std::size_t n = s_.p.size();
  const double noise = 1e-12 * std::abs(W) + 1e-300;
  bool accepted = false;
  for (int ls = 0; ls <= set_.newton.max_line_search; ++ls, alpha *= 0.5) {
    for (std::size_t k = 0; k < n; ++k) trial_[k] = s_.p.x[k] + alpha * dx_.segment<3>(3 * Eigen::Index(k));
    if (evaluate(trial_, false, nullptr) <= W + 1e-4 * alpha * slope + noise) {
      accepted = true;
      break;
    }
  }
  if (!accepted) {
    last_failure_ = "the line search found no decrease of the energy in " +
                    std::to_string(set_.newton.max_line_search + 1) + " halvings";
    return false;
  }
  s_.p.x.swap(trial_);
  return true;
}

bool Reducer::equilibrate(IncrementRecord& rec, double tolerance) {
  update_pins();
  NullSpaceInfo pins;
  pins.pinned_dofs = pinned_;
  const std::size_t n = s_.p.size();
  trial_.resize(n);
  // Forcing term of the inexact Newton solves: 2-norms of the last residual and of the residual the
  // linear model predicted for the accepted step.
  double eta = set_.linear_rtol, last_norm = 0.0, predicted = 0.0;
  for (int it = 0; it <= set_.newton.max_iterations; ++it) {
    auto t0 = std::chrono::steady_clock::now();
    const double W = evaluate(s_.p.x, true, &R_);
    apply_pinning(pins, asm_.matrix(), asm_.pattern(), R_, nullptr, group_);
    rec.t_assembly += seconds_since(t0);
    // R_ holds this rank's rows (the others are zero; a share's R_ has its rows only): the largest
    // entry over the ranks.
    const CsrMatrix& K = asm_.matrix();
    long worst = 0;
    const double res = group_.max_abs(R_, share_ ? K.row0 : 0, worst) / force_scale_;
    worst_dof_ = Eigen::Index(worst);
    if (!std::isfinite(res)) {
      if (!share_) check_finite(s_, R_, increment_, "residual force", "reduction increment");  // names the particle
      throw NumericalFault(FaultKind::NotFinite, increment_, {}, -1,
                           "reduction increment " + std::to_string(increment_) + ": the force scale " +
                               std::to_string(force_scale_) + " N is not usable");
    }
    rec.residual_history.push_back(res);
    rec.residual = res;
    if (res <= tolerance) return true;
    if (it == set_.newton.max_iterations) break;
    const double norm = group_.norm(R_);
    faults_.system(increment_, s_, asm_.matrix(), nullptr);
    if (set_.adaptive_rtol && it > 0) {
      // Eisenstat–Walker choice 1: where the residual is ruled by the nonlinearity (contacts that open
      // and close, a cut step), a tighter solve would not bring it down faster. Safeguarded against
      // dropping faster than eta^golden, and held within [linear_rtol, linear_rtol_max].
      const double floor = std::pow(eta, 1.618);
      double e = std::abs(norm - predicted) / last_norm;
      if (floor > 0.1) e = std::max(e, floor);
      eta = std::clamp(e, set_.linear_rtol, set_.linear_rtol_max);
    }
    if (!newton_direction(rec, eta)) return false;
    faults_.solution(increment_, s_, dx_);
    check_on_every_rank(share_ ? group_ : ProcessGroup(), increment_,
                        [&] { check_finite(s_, dx_, increment_, "Newton displacement", "reduction increment"); });
    // An inexact solve with a preconditioner that couples the pinned dofs (AMG) leaves small values
    // there; held particles must not move.
    for (int d : pinned_local_) dx_[d] = 0.0;
    ++rec.newton_iterations;
    // Backtracking line search on the energy (Armijo); W can only be compared to its rounding level.
    const double slope = -group_.sum(R_.dot(share_ ? dxo_ : dx_));  // dW/dα at α = 0
    if (!(slope < 0)) {
      last_failure_ = "the Newton direction is not a descent direction (dW/dalpha = " + std::to_string(slope) + ")";
      return false;
    }
    double alpha = 1.0;
    if (!line_search(W, slope, alpha)) return false;
    if (set_.adaptive_rtol) {  // the linear model's residual after the step alpha dx: (1 − alpha) R + alpha (R − K dx)
      if (share_) {  // K dx on the rows from the contacts' blocks (unpinned; the pinned rows set to 0)
        share_product(asm_.contact_operator(), s_, dx_, xo_, yo_);
        lin_ = R_ - yo_.head(K.rows());
        zero_pinned_rows(lin_);
        predicted = group_.norm((1.0 - alpha) * R_ + alpha * lin_);
      } else {
        K.multiply(dx_, lin_);  // this rank's rows
        lin_ = R_.segment(K.row0, K.rows()) - lin_;
        predicted = group_.norm((1.0 - alpha) * R_.segment(K.row0, K.rows()) + alpha * lin_);
      }
      last_norm = norm;
    }
  }
  std::ostringstream os;
  os << "Newton stopped after " << set_.newton.max_iterations << " iterations at residual " << rec.residual
     << " E_min r^2 (tolerance " << tolerance << "), largest on " << describe_dof(s_, long(worst_dof_));
  last_failure_ = os.str();
  return false;
}

int Reducer::break_bonds() {
  int count = 0;
  for (std::size_t c = 0; c < bonds_.size(); ++c) {
    Bond& b = bonds_[c];
    if (b.broken) continue;
    const ElasticBondLaw& law = laws_[std::size_t(b.law)];
    if (!std::isfinite(law.params().strength)) continue;
    const BondResponse r = law.respond(bond_radius(b), rest_length(b), b.n0, s_.p.x[std::size_t(b.j)] - s_.p.x[std::size_t(b.i)]);
    if (law.breaks(r)) {
      b.broken = true;
      count += !share_ || counts_here(b.i, b.j);  // a share: a bond two ranks hold breaks on both, counts once
    }
  }
  if (share_) count = int(group_.sum(long(count)));
  broken_total_ += count;
  return count;
}

int Reducer::detect_contacts(double& seconds) {
  const auto t0 = std::chrono::steady_clock::now();
  CellList cells;
  cells.build(s_.p.x, 2.0 * s_.max_radius(), false, 0.0, 0.0);
  if (share_) {
    // A share: the pairs with an own particle, in the local search order; a pair two ranks hold is
    // found on both (the same positions and radii), and counted once.
    const int n_own = s_.share.n_owned;
    std::vector<std::pair<int, int>> found;
    cells.for_each_pair(s_.p.x, [&](int i, int j, const Vec3& d) {
      if (i >= n_own && j >= n_own) return;
      const double reach = s_.p.radius[std::size_t(i)] + s_.p.radius[std::size_t(j)];
      if (d.squaredNorm() >= reach * reach || active_.has(ContactKind::Pair, std::min(i, j), std::max(i, j))) return;
      found.emplace_back(std::min(i, j), std::max(i, j));
    });
    long mine = 0;
    for (const auto& [i, j] : found) {
      contacts_.push_back(Contact{i, j, -1,
                                  HertzLaw(hertz_modulus(mat_params_[std::size_t(s_.p.material[std::size_t(i)])],
                                                         mat_params_[std::size_t(s_.p.material[std::size_t(j)])]))});
      active_.add(ContactKind::Pair, i, j, 0.0, 0.0);
      mine += counts_here(i, j) ? 1 : 0;
    }
    seconds += seconds_since(t0);
    return int(group_.sum(mine));
  }
  // Each rank searches the pairs of its range of cells; the new pairs, shared in rank order, are the
  // serial enumeration's, so every rank appends the same contacts in the same order.
  const auto [c0, c1] = cells.cell_range(group_.rank(), group_.size());
  std::vector<std::int64_t> found;
  cells.for_each_pair(s_.p.x, c0, c1, nullptr, [&](int i, int j, const Vec3& d) {
    const double reach = s_.p.radius[std::size_t(i)] + s_.p.radius[std::size_t(j)];
    if (d.squaredNorm() >= reach * reach || active_.has(ContactKind::Pair, std::min(i, j), std::max(i, j))) return;
    found.insert(found.end(), {std::min(i, j), std::max(i, j)});
  });
  if (!group_.serial()) found = group_.all_of(found);
  for (std::size_t q = 0; 2 * q < found.size(); ++q) {
    const int i = int(found[2 * q]), j = int(found[2 * q + 1]);
    Contact k{i, j, -1,
              HertzLaw(hertz_modulus(mat_params_[std::size_t(s_.p.material[std::size_t(i)])],
                                     mat_params_[std::size_t(s_.p.material[std::size_t(j)])]))};
    contacts_.push_back(k);
    active_.add(ContactKind::Pair, k.i, k.j, 0.0, 0.0);
  }
  seconds += seconds_since(t0);
  return int(found.size() / 2);
}

IncrementRecord Reducer::advance_to(double dv) {
  SINTER_VERIFY(dv > dv_ && dv < 1.0, InputError, "reduction: volume loss " << dv << " must be in (" << dv_ << ", 1)");
  const auto t_start = std::chrono::steady_clock::now();
  IncrementRecord rec;
  const long broken_start = broken_total_;
  const std::size_t contacts_start = contacts_.size();
  double stride = dv - dv_;
  int halvings = 0;  // consecutive failures of the current sub-increment
  ++increment_;
  refresh_ghosts_if_moved();
  if (loose_.empty()) update_pins();
  while (dv_ < dv) {
    const double dv_try = std::min(dv, dv_ + stride);
    Saved st{s_.p.x, {}, contacts_.size(), f_};
    st.broken.reserve(bonds_.size());
    for (const Bond& b : bonds_) st.broken.push_back(b.broken);
    const long broken_before = broken_total_;
    rec.residual_history.clear();
    f_ = radius_factor(dv_try);
    set_radii();
    // Predictor: the previous sub-increment's displacement, scaled to this one's change of radius.
    if (!last_dx_.empty() && last_df_ != 0.0) {
      const double scale = (f_ - st.f) / last_df_;
      if (scale > 0 && scale <= 4.0)
        for (std::size_t k = 0; k < s_.p.size(); ++k) s_.p.x[k] += scale * last_dx_[k];
    }
    // Rounds: equilibrium, then break the overstressed bonds and add the new contacts, until nothing
    // changes. Rounds that find changes need the state only to decide which bonds break, so they stop
    // at a looser tolerance (kRoundTolerance: a force error of 1e-4 E_min r̄², under 1 % of the force that
    // breaks a 100 MPa bond, about 1e-4 r̄ in displacement against the ~0.05 r̄ a bond stretches before
    // it breaks); the last round is always converged to the full tolerance.
    bool ok = false;
    bool loose_round = set_.newton.tolerance < kRoundTolerance;
    last_failure_ = "bonds still breaking after reduction.max_rounds = " + std::to_string(set_.max_rounds) + " rounds";
    const auto restore = [&] {  // the state of the last equilibrium
      s_.p.x = st.x;
      for (std::size_t c = 0; c < bonds_.size(); ++c) bonds_[c].broken = st.broken[c];
      broken_total_ = broken_before;
      contacts_.resize(st.contacts);
      active_.truncate(bonds_.size() + st.contacts);
      f_ = st.f;
      set_radii();
      update_pins();
    };
    try {
      for (int round = 0; round < set_.max_rounds; ++round) {
        ++rec.rounds;
        if (!equilibrate(rec, loose_round ? kRoundTolerance : set_.newton.tolerance)) break;
        const int changes = break_bonds() + detect_contacts(rec.t_contacts);
        if (changes > 0) continue;
        if (loose_round) {  // nothing changed at the loose tolerance: converge fully and check again
          loose_round = false;
          continue;
        }
        ok = true;
        break;
      }
      if (ok) faults_.centres(increment_, s_.p.x, domain_);
      if (ok)
        check_on_every_rank(share_ ? group_ : ProcessGroup(), increment_, [&] {
          check_in_domain(s_, nullptr, 0.0, domain_, increment_, &st.x, "reduction increment");
        });
    } catch (const NumericalError&) {
      restore();
      throw;
    }
    if (ok) {
      last_dx_.resize(s_.p.size());
      for (std::size_t k = 0; k < s_.p.size(); ++k) last_dx_[k] = s_.p.x[k] - st.x[k];
      last_df_ = f_ - st.f;
      dv_ = dv_try;
      if (halvings > 0) stride *= 2.0;  // after a cut-back, try longer sub-increments again
      halvings = 0;
      continue;
    }
    // Cut back: restore the state of the last equilibrium and halve the sub-increment.
    restore();
    ++rec.cutbacks;
    ++halvings;
    stride *= 0.5;
    if (halvings > set_.max_cutbacks) {
      std::ostringstream os;
      os << "reduction increment " << increment_ << ": no equilibrium found from volume loss " << dv_ << " to "
         << dv_try << " after " << halvings - 1 << " cut-backs; last failure: " << last_failure_
         << " (raise reduction.max_cutbacks or newton_max_iterations)";
      std::vector<std::int64_t> ids;
      if (share_) {
        if (const std::int64_t id = worst_dof_ >= 0 ? particle_id(s_, long(worst_dof_ / 3)) : -1; id >= 0) ids.push_back(id);
      } else if (worst_dof_ >= 0 && worst_dof_ / 3 < Eigen::Index(s_.p.size())) {
        ids.push_back(s_.p.id[std::size_t(worst_dof_ / 3)]);
      }
      throw NumericalFault(FaultKind::Equilibrium, increment_, ids, -1, os.str(), long(worst_dof_));
    }
  }
  rec.volume_loss = dv_;
  rec.radius_factor = f_;
  rec.bonds_broken = int(broken_total_ - broken_start);
  rec.contacts_gained = int(contacts_.size() - contacts_start);
  if (share_) {  // the whole sample's: each contact counted by one rank
    long mine = 0;
    for (std::size_t k = contacts_start; k < contacts_.size(); ++k) mine += counts_here(contacts_[k].i, contacts_[k].j);
    rec.contacts_gained = int(group_.sum(mine));
  }
  rec.seconds = seconds_since(t_start);
  return rec;
}

double Reducer::residual_force() {
  update_pins();
  evaluate(s_.p.x, true, &R_);
  zero_pinned_rows(R_);
  return group_.max(R_.lpNorm<Eigen::Infinity>());
}

}  // namespace sinter
