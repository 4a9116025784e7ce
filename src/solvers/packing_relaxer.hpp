#pragma once
/// The relaxation of green packing (green_packing.cpp): Jacobi sweeps of the compaction contact law
/// (models/repulsion_law.hpp) over Verlet lists, on one process or split over several.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <unordered_set>
#include <vector>

#include "assembly/cell_list.hpp"
#include "core/sample.hpp"
#include "models/repulsion_law.hpp"
#include "parallel/partition.hpp"
#include "core/process_group.hpp"

namespace sinter::packing {

/// Key of a pair of particle ids (the same for either order).
inline std::uint64_t pair_key(std::int64_t a, std::int64_t b) {
  if (a > b) std::swap(a, b);
  return (std::uint64_t(std::uint32_t(a)) << 32) | std::uint32_t(b);
}

/// Gap between the intervals [lo, hi] and [b_lo, b_hi] along an axis of period `period` (0: not
/// periodic), over the images of the second shifted by 0 and ± period.
inline double interval_gap(double lo, double hi, double b_lo, double b_hi, double period) {
  double best = std::max({0.0, b_lo - hi, lo - b_hi});
  if (period > 0)
    for (double s : {-period, period}) best = std::min(best, std::max({0.0, b_lo + s - hi, lo - (b_hi + s)}));
  return best;
}

// Jacobi relaxation of the adhesive-repulsive network with Verlet lists. The sweeps work on local
// copies of the particles they touch, stored in the cell-list order (neighbours close in memory);
// the arithmetic, and its order, is that of the pair list, so the layout changes no bit. On a
// group of several processes each rank holds its own particles (fixed for the whole packing) and
// ghosts, copies of the other ranks' particles within reach (fetched at every rebuild of the pair
// list, their positions sent by their owners after every sweep); it bins them in id order on the
// whole sample's grid, so its pair list is the part of the serial one that touches its particles, in
// the serial order: each particle's correction is summed exactly as on one process, and the packing
// is the serial one bit for bit. A pair between two ranks is held by both, which evolve its bond
// state alike, so a rank never needs another's pair states.
class Relaxer {
 public:
  /// s: the whole sample (one process) or this rank's own particles; soft_of_material: stiffness
  /// relative to the powder's, per material; mean_r, max_r (m) and n_whole: of the whole sample.
  Relaxer(Sample& s, const RepulsionLaw& law, std::vector<double> soft_of_material, double mean_r, double max_r,
          long n_whole, const ProcessGroup& group)
      : s_(s), law_(law), soft_of_mat_(std::move(soft_of_material)), mean_r_(mean_r), max_r_(max_r),
        n_whole_(n_whole), group_(group), n_own_(int(s.p.size())) {
    wall_bottom_.assign(std::size_t(n_own_), 0);
    wall_top_.assign(std::size_t(n_own_), 0);
  }

  void rebuild() {
    // Keep bond states of the old list.
    for (std::size_t k = 0; k < pi_.size(); ++k) {
      const std::uint64_t key = pair_key(s_.p.id[std::size_t(pi_[k])], s_.p.id[std::size_t(pj_[k])]);
      if (bonded_[k]) bonds_.insert(key);
      else bonds_.erase(key);
    }
    pi_.clear();
    pj_.clear();
    bonded_.clear();
    skin_ = 0.3 * mean_r_;
    const double reach = 2.0 * max_r_ + skin_;
    const bool serial = group_.serial();
    if (!serial) fetch_ghosts(reach * (1 + 1e-9));
    const auto& r = s_.p.radius;
    const std::size_t n = s_.p.size();
    // Binned in id order (the serial index order) on the whole sample's grid.
    by_id_.resize(n);
    std::iota(by_id_.begin(), by_id_.end(), 0);
    if (!serial)
      std::sort(by_id_.begin(), by_id_.end(), [&](int a, int b) { return s_.p.id[std::size_t(a)] < s_.p.id[std::size_t(b)]; });
    xs_.resize(n);
    for (std::size_t k = 0; k < n; ++k) xs_[k] = s_.p.x[std::size_t(by_id_[k])];
    double zlo = 1e300, zhi = -1e300;
    for (int a = 0; a < n_own_; ++a) {
      zlo = std::min(zlo, s_.p.x[std::size_t(a)].z());
      zhi = std::max(zhi, s_.p.x[std::size_t(a)].z());
    }
    zlo = group_.min(zlo);
    zhi = group_.max(zhi);
    cells_.build(xs_, reach, true, s_.box.lx, s_.box.ly, Vec3(0, 0, zlo), Vec3(s_.box.lx, s_.box.ly, zhi),
                 std::size_t(n_whole_));
    const std::vector<char>* wanted = nullptr;  // on several ranks: the cells that hold a particle of this one
    if (!serial) {
      wanted_cells_.assign(std::size_t(cells_.cells()), 0);
      for (std::size_t k = 0; k < n; ++k)
        if (by_id_[k] < n_own_) wanted_cells_[std::size_t(cells_.cell_of_particle(int(k)))] = 1;
      wanted = &wanted_cells_;
    }
    cells_.for_each_pair(xs_, wanted, [&](int a, int b, const Vec3& d) {
      const int i = by_id_[std::size_t(a)], j = by_id_[std::size_t(b)];
      if (i >= n_own_ && j >= n_own_) return;  // two ghosts: their owners' pair
      const double rr = r[std::size_t(i)] + r[std::size_t(j)] + skin_;
      if (d.squaredNorm() < rr * rr) {
        pi_.push_back(i);
        pj_.push_back(j);
        bonded_.push_back(bonds_.count(pair_key(s_.p.id[std::size_t(i)], s_.p.id[std::size_t(j)])) ? 1 : 0);
      }
    });
    x_ref_.assign(s_.p.x.begin(), s_.p.x.begin() + n_own_);
    // The local copies: the own particles and the other ends of their pairs, in cell order.
    lid_.assign(n, serial ? 0 : -1);
    for (int a = 0; a < n_own_; ++a) lid_[std::size_t(a)] = 0;
    for (std::size_t k = 0; k < pi_.size(); ++k) lid_[std::size_t(pi_[k])] = lid_[std::size_t(pj_[k])] = 0;
    local_.clear();
    for (int k : cells_.particles_by_cell())
      if (lid_[std::size_t(by_id_[std::size_t(k)])] == 0) local_.push_back(by_id_[std::size_t(k)]);
    const std::size_t nl = local_.size();
    xl_.resize(nl);
    rl_.resize(nl);
    softl_.resize(nl);
    minel_.resize(nl);
    owned_l_.clear();
    for (std::size_t l = 0; l < nl; ++l) {
      const std::size_t g = std::size_t(local_[l]);
      lid_[g] = int(l);
      xl_[l] = s_.p.x[g];
      rl_[l] = r[g];
      softl_[l] = soft_of_mat_[std::size_t(s_.p.material[g])];
      minel_[l] = int(g) < n_own_;
      if (minel_[l]) owned_l_.push_back(l);
    }
    li_.resize(pi_.size());
    lj_.resize(pj_.size());
    for (std::size_t k = 0; k < pi_.size(); ++k) {
      li_[k] = lid_[std::size_t(pi_[k])];
      lj_[k] = lid_[std::size_t(pj_[k])];
    }
    displ_.resize(nl);
    ksuml_.resize(nl);
    forcel_.resize(nl);
  }

  // One sweep; returns the largest |excess| / R*.
  double sweep(double top) {
    for (std::size_t l : owned_l_) {  // the entries this rank sums into
      displ_[l].setZero();
      ksuml_[l] = 0.0;
    }
    double worst = 0.0;
    const auto& r = rl_;
    const double lx = s_.box.lx, ly = s_.box.ly;
    for (std::size_t k = 0; k < li_.size(); ++k) {
      const int i = li_[k], j = lj_[k];
      Vec3 d = xl_[j] - xl_[i];
      d.x() -= lx * std::round(d.x() / lx);
      d.y() -= ly * std::round(d.y() / ly);
      const double dist = d.norm();
      const double rs = r[i] * r[j] / (r[i] + r[j]);
      bool b = bonded_[k];
      const double kc = stiffness(i, j);
      const double e = law_.excess(r[i] + r[j] - dist, rs, b) * kc;
      bonded_[k] = b;
      if (e == 0.0) continue;
      worst = std::max(worst, std::abs(e) / rs);
      const Vec3 nrm = d / dist;
      // Split the correction by size: the smaller particle moves more.
      const double wi = r[j] / (r[i] + r[j]), wj = r[i] / (r[i] + r[j]);
      if (minel_[std::size_t(i)]) {
        displ_[i] -= e * wi * nrm;
        ksuml_[i] += kc;
      }
      if (minel_[std::size_t(j)]) {
        displ_[j] += e * wj * nrm;
        ksuml_[j] += kc;
      }
    }
    for (std::size_t l : owned_l_) {
      const std::size_t g = std::size_t(local_[l]);
      bool b = wall_bottom_[g];
      double e = law_.excess(r[l] - xl_[l].z(), r[l], b);
      wall_bottom_[g] = b;
      if (e != 0.0) {
        displ_[l].z() += e;
        ksuml_[l] += 1.0;
        worst = std::max(worst, std::abs(e) / r[l]);
      }
      b = wall_top_[g];
      e = law_.excess(r[l] - (top - xl_[l].z()), r[l], b);
      wall_top_[g] = b;
      if (e != 0.0) {
        displ_[l].z() -= e;
        ksuml_[l] += 1.0;
        worst = std::max(worst, std::abs(e) / r[l]);
      }
    }
    double maxmove = 0.0;
    worst = group_.max(worst);
    // Heavy-ball momentum with adaptive restart: the step keeps beta of the previous one, and is
    // reset whenever the residual grows (beta = 0: plain Jacobi projection).
    if (beta_ > 0) {
      vel_.resize(std::size_t(n_own_), Vec3::Zero());
      if (worst > last_worst_) std::fill(vel_.begin(), vel_.end(), Vec3::Zero());
      last_worst_ = worst;
    }
    for (std::size_t l : owned_l_) {
      const std::size_t g = std::size_t(local_[l]);
      // Jacobi step: the summed corrections over the particle's stiffness (its own, plus its contacts').
      Vec3 dx = ksuml_[l] > 0 ? Vec3(displ_[l] * (0.8 / (softl_[l] + ksuml_[l]))) : Vec3(Vec3::Zero());
      if (beta_ > 0) {
        vel_[g] = beta_ * vel_[g] + dx;
        dx = vel_[g];
      }
      if (dx.isZero(0.0)) continue;
      xl_[l] += dx;
      s_.p.x[g] = xl_[l];
      maxmove = std::max(maxmove, (s_.p.x[g] - x_ref_[g]).norm());
    }
    if (!group_.serial()) {
      send_positions();
      maxmove = group_.max(maxmove);
    }
    if (maxmove > 0.5 * skin_) rebuild();
    return worst;
  }

  // Equilibrium residual: largest |net force| / (k R) over particles, and the largest overlap h/R*
  // of any pair (no motion, bond states unchanged). Adhesive bonds may stay stretched or compressed
  // at equilibrium, so the residual, not the overlap, says whether the packing has relaxed.
  double measure(double top, double* max_overlap) {
    std::vector<Vec3>& f = forcel_;
    for (std::size_t l : owned_l_) f[l].setZero();
    double over = 0.0;
    const auto& r = rl_;
    for (std::size_t k = 0; k < li_.size(); ++k) {
      const int i = li_[k], j = lj_[k];
      Vec3 d = xl_[j] - xl_[i];
      d.x() -= s_.box.lx * std::round(d.x() / s_.box.lx);
      d.y() -= s_.box.ly * std::round(d.y() / s_.box.ly);
      const double rs = r[i] * r[j] / (r[i] + r[j]);
      const double dist = d.norm(), h = r[i] + r[j] - dist;
      over = std::max(over, h / rs);
      bool b = bonded_[k];
      const Vec3 e = law_.excess(h, rs, b) * stiffness(i, j) * d / dist;
      if (minel_[std::size_t(i)]) f[i] -= e;
      if (minel_[std::size_t(j)]) f[j] += e;
    }
    double worst = 0.0;
    for (std::size_t l : owned_l_) {
      const std::size_t g = std::size_t(local_[l]);
      bool b = wall_bottom_[g];
      f[l].z() += law_.excess(r[l] - xl_[l].z(), r[l], b);
      b = wall_top_[g];
      f[l].z() -= law_.excess(r[l] - (top - xl_[l].z()), r[l], b);
      worst = std::max(worst, f[l].norm() / r[l]);
    }
    if (max_overlap) *max_overlap = group_.max(over);
    return group_.max(worst);
  }
  /// Bonded pairs (each counted by the owner of its particle of lower id).
  long bonded_pairs() const {
    long c = 0;
    for (std::size_t k = 0; k < pi_.size(); ++k) c += bonded_[k] && pi_[k] < n_own_;
    return group_.sum(c);
  }
  /// Most particles this rank held at once (own and ghosts; the whole sample on one process).
  long largest_part() const { return group_.serial() ? long(s_.p.size()) : group_.max(double(largest_)); }
  /// Drops the ghosts: the sample holds this rank's own particles again.
  void drop_ghosts() { s_.p.resize(std::size_t(n_own_)); }
  void set_momentum(double beta) { beta_ = beta; }
  /// Forgets the momentum (after an affine compaction increment moved every particle).
  void reset_momentum() {
    std::fill(vel_.begin(), vel_.end(), Vec3::Zero());
    last_worst_ = 1e300;
  }
  void reset_top_bonds() { std::fill(wall_top_.begin(), wall_top_.end(), 0); }

 private:
  /// Relative stiffness of a contact (local indices): two springs in series, 1 for two powder particles.
  double stiffness(int i, int j) const {
    return 2.0 / (1.0 / softl_[std::size_t(i)] + 1.0 / softl_[std::size_t(j)]);
  }

  /// Replaces the ghosts by the owners' copies of every particle within `halo` (m) of this rank's
  /// bounding box (periodic in x and y), and makes the plan of send_positions (collective).
  void fetch_ghosts(double halo) {
    s_.p.resize(std::size_t(n_own_));
    Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
    for (const Vec3& x : s_.p.x) {
      lo = lo.cwiseMin(x);
      hi = hi.cwiseMax(x);
    }
    const std::vector<double> boxes = group_.all_of(std::vector<double>{lo.x(), lo.y(), lo.z(), hi.x(), hi.y(), hi.z()});
    const double period[3] = {s_.box.lx, s_.box.ly, 0.0};
    const int P = group_.size();
    // The ranks whose box is within the halo of this one's, then the particles near each such box.
    std::vector<int> near;
    for (int q = 0; q < P; ++q) {
      if (q == group_.rank() || n_own_ == 0) continue;
      const double* b = &boxes[6 * std::size_t(q)];
      if (b[0] > b[3]) continue;  // no particle there
      double g2 = 0.0;
      for (int d = 0; d < 3; ++d) g2 += std::pow(interval_gap(lo[d], hi[d], b[d], b[3 + d], period[d]), 2);
      if (g2 <= halo * halo) near.push_back(q);
    }
    send_.assign(std::size_t(P), {});
    std::vector<std::vector<char>> out(static_cast<std::size_t>(P));
    for (int q : near) {
      const double* b = &boxes[6 * std::size_t(q)];
      for (int a = 0; a < n_own_; ++a) {
        if (box_distance(s_.p.x[std::size_t(a)], b, b + 3, period) > halo) continue;
        send_[std::size_t(q)].push_back(a);
        put_bytes(out[std::size_t(q)], record_of(s_.p, std::size_t(a)));
      }
    }
    const std::vector<char> got = group_.exchange(out);
    for (std::size_t at = 0; at < got.size();) add_particle(s_.p, get_bytes<ParticleRecord>(got, at));
    largest_ = std::max(largest_, long(s_.p.size()));
  }

  /// Every rank's particles to the ranks that hold them as ghosts (the plan of fetch_ghosts), and
  /// the ghosts' local copies refreshed (collective).
  void send_positions() {
    std::vector<std::vector<char>> out(send_.size());
    for (std::size_t q = 0; q < send_.size(); ++q)
      for (int a : send_[q])
        for (int d = 0; d < 3; ++d) put_bytes(out[q], s_.p.x[std::size_t(a)][d]);
    const std::vector<char> got = group_.exchange(out);
    std::size_t at = 0;
    for (std::size_t a = std::size_t(n_own_); a < s_.p.size(); ++a)
      for (int d = 0; d < 3; ++d) s_.p.x[a][d] = get_bytes<double>(got, at);
    for (std::size_t l = 0; l < local_.size(); ++l)
      if (!minel_[l]) xl_[l] = s_.p.x[std::size_t(local_[l])];
  }

  Sample& s_;
  RepulsionLaw law_;
  std::vector<double> soft_of_mat_;
  double mean_r_, max_r_;
  long n_whole_;
  ProcessGroup group_;
  int n_own_;                                // particles [0, n_own_) are this rank's, the rest ghosts
  long largest_ = 0;                         // most local particles so far
  CellList cells_;
  std::vector<int> by_id_;                   // the local particles in id order (rebuild)
  std::vector<Vec3> xs_;                     // their positions, binned by rebuild
  std::vector<int> pi_, pj_;                 // the pairs (local particles, lower id first), in the serial order
  std::vector<char> bonded_, wall_bottom_, wall_top_;
  std::unordered_set<std::uint64_t> bonds_;  // bonded pairs by ids
  std::vector<Vec3> x_ref_;
  double skin_ = 0.0;
  double beta_ = 0.0, last_worst_ = 1e300;
  std::vector<Vec3> vel_;
  std::vector<char> wanted_cells_;           // cells holding one of this rank's particles (several ranks)
  std::vector<std::vector<int>> send_;       // per rank: the own particles it holds as ghosts, in order
  // The local copies, in cell order: particle index, position, radius, softness, own flag; the
  // pairs in local indices; the per-particle sums of a sweep and of measure.
  std::vector<int> local_, lid_, li_, lj_;
  std::vector<Vec3> xl_, displ_, forcel_;
  std::vector<double> rl_, softl_, ksuml_;
  std::vector<char> minel_;
  std::vector<std::size_t> owned_l_;
};

}  // namespace sinter::packing
