#include "solvers/green_packing.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <unordered_set>

#include "assembly/cell_list.hpp"
#include "core/error.hpp"

namespace sinter {

std::vector<long> species_counts(const Layer& layer, long n_total, double solid_volume) {
  const std::size_t ns = layer.species.size();
  std::vector<double> ideal(ns);
  double wsum = 0.0;
  for (std::size_t k = 0; k < ns; ++k) {
    ideal[k] = layer.species[k].volume_fraction / layer.species[k].mean_volume();
    wsum += ideal[k];
  }
  const double total = n_total > 0 ? double(n_total) : solid_volume * wsum;
  std::vector<long> n(ns);
  std::vector<std::pair<double, std::size_t>> rem;
  long assigned = 0;
  for (std::size_t k = 0; k < ns; ++k) {
    const double x = ideal[k] / wsum * total;
    n[k] = long(std::floor(x));
    assigned += n[k];
    rem.emplace_back(x - std::floor(x), k);
  }
  const long target = long(std::llround(total));
  std::stable_sort(rem.begin(), rem.end(), [](auto& a, auto& b) { return a.first > b.first; });
  for (std::size_t k = 0; assigned < target && k < rem.size(); ++k, ++assigned) ++n[rem[k].second];
  return n;
}

namespace {

bool is_fugitive(const MaterialTable& m, int mat) { return m.items[std::size_t(mat)].phase == Phase::Fugitive; }

std::uint64_t pair_key(int i, int j) { return (std::uint64_t(std::uint32_t(i)) << 32) | std::uint32_t(j); }

// Random sequential addition of spheres (largest first) into [0,lx)×[0,ly)×[0,h]; the centre of
// particle a goes in [zlo[a], zhi[a]].
void place_random(Sample& s, double h, const std::vector<double>& zlo, const std::vector<double>& zhi, Rng& rng) {
  const std::size_t n = s.p.size();
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](auto a, auto b) { return s.p.radius[a] > s.p.radius[b]; });
  const double rmax = s.max_radius();
  const double cell = 2.0 * rmax;
  const int nx = std::max(1, int(s.box.lx / cell)), ny = std::max(1, int(s.box.ly / cell));
  const int nz = std::max(1, int(h / cell));
  std::vector<std::vector<int>> grid(std::size_t(nx) * ny * nz);
  auto cell_of = [&](const Vec3& x, int& cx, int& cy, int& cz) {
    cx = std::min(nx - 1, int(x.x() / s.box.lx * nx));
    cy = std::min(ny - 1, int(x.y() / s.box.ly * ny));
    cz = std::clamp(int(x.z() / h * nz), 0, nz - 1);
  };
  for (std::size_t q = 0; q < n; ++q) {
    const std::size_t a = order[q];
    const double r = s.p.radius[a];
    bool ok = false;
    for (int attempt = 0; attempt < 100000 && !ok; ++attempt) {
      Vec3 x(rng.uniform(0, s.box.lx), rng.uniform(0, s.box.ly), rng.uniform(zlo[a], zhi[a]));
      int cx, cy, cz;
      cell_of(x, cx, cy, cz);
      ok = true;
      for (int dz = -1; dz <= 1 && ok; ++dz) {
        const int z2 = cz + dz;
        if (z2 < 0 || z2 >= nz) continue;
        for (int dy = -1; dy <= 1 && ok; ++dy)
          for (int dx = -1; dx <= 1 && ok; ++dx) {
            const int x2 = (cx + dx + nx) % nx, y2 = (cy + dy + ny) % ny;
            for (int b : grid[(std::size_t(z2) * ny + y2) * nx + x2]) {
              Vec3 d = s.p.x[b] - x;
              d.x() -= s.box.lx * std::round(d.x() / s.box.lx);
              d.y() -= s.box.ly * std::round(d.y() / s.box.ly);
              const double rr = r + s.p.radius[b];
              if (d.squaredNorm() < rr * rr) {
                ok = false;
                break;
              }
            }
          }
      }
      if (ok) {
        s.p.x[a] = x;
        grid[(std::size_t(cz) * ny + cy) * nx + cx].push_back(int(a));
      }
    }
    SINTER_VERIFY(ok, InputError, "random placement failed: the box is too small for the particles");
  }
}

// Jacobi relaxation of the adhesive-repulsive network with Verlet lists. The sweeps work on local
// copies of the particles they touch, stored in the cell-list order (neighbours close in memory);
// the arithmetic, and its order, is that of the pair list, so the layout changes no bit. On a
// group of several processes every rank holds all positions and moves the particles it owns (a z
// slab of the placement); its pair list holds the pairs that touch them, in the serial order, so
// each particle's correction is summed exactly as in one process and the packing is the serial one
// bit for bit. (Ownership is fixed for the whole packing, so a rank never needs another's pair states.)
class Relaxer {
 public:
  /// softness[i]: stiffness of particle i relative to the powder's (pore formers are softer).
  Relaxer(Sample& s, const RepulsionLaw& law, std::vector<double> softness, const ProcessGroup& group)
      : s_(s), law_(law), soft_(std::move(softness)), group_(group) {
    const std::size_t n = s_.p.size();
    mine_.assign(n, 1);
    lid_.assign(n, -1);
    if (group_.serial()) return;
    // Ownership for the whole packing: equal shares of the particles in order of their placed height
    // (compaction keeps that order roughly, so few pairs join two ranks).
    std::vector<std::size_t> by_z(n);
    std::iota(by_z.begin(), by_z.end(), 0);
    std::stable_sort(by_z.begin(), by_z.end(), [&](auto a, auto b) { return s_.p.x[a].z() < s_.p.x[b].z(); });
    std::vector<int> owner(n);
    const int P = group_.size();
    counts_.assign(std::size_t(P), 0);
    for (std::size_t q = 0; q < n; ++q) {
      const int r = int(std::size_t(P) * q / n);
      owner[by_z[q]] = r;
      counts_[std::size_t(r)] += 3;
    }
    displs_.assign(std::size_t(P), 0);
    for (std::size_t r = 1; r < displs_.size(); ++r) displs_[r] = displs_[r - 1] + counts_[r - 1];
    for (int r = 0; r < P; ++r)  // all ranks' particles in rank order, each rank's in index order
      for (std::size_t a = 0; a < n; ++a)
        if (owner[a] == r) gather_order_.push_back(a);
    for (std::size_t a = 0; a < n; ++a) mine_[a] = owner[a] == group_.rank();
    for (std::size_t a = 0; a < n; ++a)
      if (mine_[a]) owned_.push_back(a);
  }

  void rebuild() {
    // Keep bond states of the old list.
    for (std::size_t k = 0; k < pi_.size(); ++k) {
      if (bonded_[k]) bonds_.insert(pair_key(pi_[k], pj_[k]));
      else bonds_.erase(pair_key(pi_[k], pj_[k]));
    }
    pi_.clear();
    pj_.clear();
    bonded_.clear();
    skin_ = 0.3 * s_.mean_radius();
    cells_.build(s_.p.x, 2.0 * s_.max_radius() + skin_, true, s_.box.lx, s_.box.ly);
    const auto& r = s_.p.radius;
    const bool serial = group_.serial();
    const std::vector<char>* wanted = nullptr;  // on several ranks: the cells that hold a particle of this one
    if (!serial) {
      wanted_cells_.assign(std::size_t(cells_.cells()), 0);
      for (std::size_t a : owned_) wanted_cells_[std::size_t(cells_.cell_of_particle(int(a)))] = 1;
      wanted = &wanted_cells_;
    }
    cells_.for_each_pair(s_.p.x, wanted, [&](int i, int j, const Vec3& d) {
      if (!mine_[std::size_t(i)] && !mine_[std::size_t(j)]) return;  // another rank's pair: never needed here
      const double rr = r[i] + r[j] + skin_;
      if (d.squaredNorm() < rr * rr) {
        pi_.push_back(i);
        pj_.push_back(j);
        bonded_.push_back(bonds_.count(pair_key(i, j)) ? 1 : 0);
      }
    });
    x_ref_ = s_.p.x;
    // The local particles: this rank's own and the other ends of its pairs, in cell order.
    if (serial) {
      local_ = cells_.particles_by_cell();
    } else {
      std::fill(lid_.begin(), lid_.end(), -1);
      for (std::size_t a : owned_) lid_[a] = 0;
      for (std::size_t k = 0; k < pi_.size(); ++k) lid_[std::size_t(pi_[k])] = lid_[std::size_t(pj_[k])] = 0;
      local_.clear();
      for (int g : cells_.particles_by_cell())
        if (lid_[std::size_t(g)] == 0) local_.push_back(g);
    }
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
      softl_[l] = soft_[g];
      minel_[l] = mine_[g];
      if (mine_[g]) owned_l_.push_back(l);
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
    const std::size_t n = s_.p.size();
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
    wall_bottom_.resize(n, 0);
    wall_top_.resize(n, 0);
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
      vel_.resize(n, Vec3::Zero());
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
      share_positions();
      maxmove = group_.max(maxmove);
    }
    if (maxmove > 0.5 * skin_) rebuild();
    return worst;
  }

  /// Every rank's moved particles to every rank (the positions are then the same everywhere), and
  /// the other ranks' particles among the local ones refreshed.
  void share_positions() {
    std::vector<double>& mine = send_;
    std::vector<double>& all = receive_;
    mine.resize(3 * owned_.size());
    all.resize(3 * gather_order_.size());
    for (std::size_t q = 0; q < owned_.size(); ++q)
      for (int d = 0; d < 3; ++d) mine[3 * q + std::size_t(d)] = s_.p.x[owned_[q]][d];
    MPI_Allgatherv(mine.data(), int(mine.size()), MPI_DOUBLE, all.data(), counts_.data(), displs_.data(), MPI_DOUBLE,
                   group_.comm());
    for (std::size_t q = 0; q < gather_order_.size(); ++q)
      s_.p.x[gather_order_[q]] = Vec3(all[3 * q], all[3 * q + 1], all[3 * q + 2]);
    for (std::size_t l = 0; l < local_.size(); ++l)
      if (!minel_[l]) xl_[l] = s_.p.x[std::size_t(local_[l])];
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
  /// Bonded pairs (each counted by the owner of its first particle).
  long bonded_pairs() const {
    long c = 0;
    for (std::size_t k = 0; k < pi_.size(); ++k) c += bonded_[k] && mine_[std::size_t(pi_[k])];
    return group_.sum(c);
  }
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

  Sample& s_;
  RepulsionLaw law_;
  std::vector<double> soft_;
  CellList cells_;
  std::vector<int> pi_, pj_;  // the pairs (particle indices), in the order of the serial pair list
  std::vector<char> bonded_, wall_bottom_, wall_top_;
  std::unordered_set<std::uint64_t> bonds_;
  std::vector<Vec3> x_ref_;
  double skin_ = 0.0;
  double beta_ = 0.0, last_worst_ = 1e300;
  std::vector<Vec3> vel_;
  ProcessGroup group_;
  std::vector<char> mine_;                  // particle moved by this rank (all of them when serial)
  std::vector<std::size_t> owned_;          // those particles, in index order (several ranks)
  std::vector<char> wanted_cells_;          // cells holding one of them (rebuild, several ranks)
  std::vector<std::size_t> gather_order_;   // every rank's owned_, in rank order
  std::vector<int> counts_, displs_;        // doubles per rank in share_positions
  std::vector<double> send_, receive_;      // share_positions' buffers, kept between sweeps
  // The local copies, in cell order: particle index, position, radius, softness, own flag; the
  // pairs in local indices; the per-particle sums of a sweep and of measure.
  std::vector<int> local_, lid_, li_, lj_;
  std::vector<Vec3> xl_, displ_, forcel_;
  std::vector<double> rl_, softl_, ksuml_;
  std::vector<char> minel_;
  std::vector<std::size_t> owned_l_;
};

}  // namespace

Sample pack_layer(const Layer& layer, const MaterialTable& mats, const PackingSettings& set, PackingReport* rep,
                  const ProcessGroup& group) {
  Layer one = layer;
  if (one.particles == 0 && one.green_thickness == 0) {
    one.particles = set.n_particles;
    one.green_thickness = set.n_particles > 0 ? 0.0 : set.green_height;
  }
  return pack_stack({one}, mats, set, rep, group);
}

std::vector<std::vector<long>> stack_counts(const std::vector<Layer>& layers, const MaterialTable& mats,
                                            const PackingSettings& set) {
  std::vector<std::vector<long>> counts;
  const double area = set.lx * set.ly;
  for (std::size_t l = 0; l < layers.size(); ++l) {
    const Layer& layer = layers[l];
    SINTER_VERIFY((layer.particles > 0) != (layer.green_thickness > 0), InputError,
                  "layer " << l << " needs exactly one of a particle count and a green thickness");
    // Solid volume the green thickness implies (non-fugitive solid + fugitive share).
    double fug_frac = 0.0;
    for (const auto& sp : layer.species)
      if (is_fugitive(mats, sp.material)) fug_frac += sp.volume_fraction;
    SINTER_VERIFY(fug_frac < 1.0, InputError, "layer " << l << " has no non-fugitive species");
    const double vs_target = layer.green_thickness > 0 ? (1 - set.porosity) * area * layer.green_thickness / (1 - fug_frac)
                                                       : 0.0;
    counts.push_back(species_counts(layer, layer.particles, vs_target));
  }
  return counts;
}

Sample pack_stack(const std::vector<Layer>& layers, const MaterialTable& mats, const PackingSettings& set,
                  PackingReport* rep, const ProcessGroup& group) {
  auto t0 = std::chrono::steady_clock::now();
  SINTER_VERIFY(set.lx > 0 && set.ly > 0, InputError, "box lateral size must be > 0");
  SINTER_VERIFY(set.porosity > 0 && set.porosity < 1, InputError, "green porosity must be in (0, 1)");
  SINTER_VERIFY(set.initial_porosity > set.porosity && set.initial_porosity < 1, InputError,
                "initial (placement) porosity must be between the green porosity and 1");
  SINTER_VERIFY(!layers.empty(), InputError, "the packing has no layers");
  Rng rng(set.seed);
  Sample s;
  s.box.lx = set.lx;
  s.box.ly = set.ly;
  s.box.periodic_xy = true;
  const double area = set.lx * set.ly;
  std::int64_t next_id = 0;
  int species_offset = 0;
  std::vector<double> v_keep(layers.size(), 0.0), v_all(layers.size(), 0.0);
  const std::vector<std::vector<long>> all_counts = stack_counts(layers, mats, set);
  for (std::size_t l = 0; l < layers.size(); ++l) {
    const Layer& layer = layers[l];
    const std::vector<long>& counts = all_counts[l];
    for (std::size_t k = 0; k < layer.species.size(); ++k)
      for (long q = 0; q < counts[k]; ++q) {
        const double r = 0.5 * layer.species[k].draw_diameter(rng);
        s.p.add(next_id++, Vec3::Zero(), r, layer.species[k].material, species_offset + int(k), int(l));
        const double v = 4.0 / 3.0 * M_PI * r * r * r;
        v_all[l] += v;
        if (!is_fugitive(mats, layer.species[k].material)) v_keep[l] += v;
      }
    species_offset += int(layer.species.size());
    SINTER_VERIFY(v_keep[l] > 0, InputError, "layer " << l << " has no non-fugitive particles");
  }
  SINTER_VERIFY(s.p.size() > 0, InputError, "the packing has no particles");
  SINTER_VERIFY(2.0 * s.max_radius() * 3.0 <= std::min(set.lx, set.ly), InputError,
                "box lateral size must be at least 3 largest-particle diameters");
  // Each layer's band is proportional to the volume that stays, so that one affine compaction of
  // the whole stack brings every layer to the green porosity (after pore-former removal).
  double keep_total = 0.0;
  for (double v : v_keep) keep_total += v;
  const double h_final = keep_total / ((1 - set.porosity) * area);
  double h_place = h_final;
  for (std::size_t l = 0; l < layers.size(); ++l) {
    const double w = v_keep[l] / keep_total;
    h_place = std::max(h_place, v_all[l] / ((1 - set.initial_porosity) * area * w));
    // Beyond random close packing only if soft pore formers take the overlap (SPEC §3: the target is
    // met after their removal, so a pore-former-rich layer is denser than RCP before it).
    const double limit = v_all[l] > v_keep[l] * (1 + 1e-9) ? 0.80 : 0.74;
    SINTER_VERIFY(v_all[l] / (area * h_final * w) < limit, InputError,
                  "impossible green porosity " << set.porosity << ": the solid of layer " << l
                                               << " (with pore formers) would fill "
                                               << v_all[l] / (area * h_final * w) << " of its thickness");
  }
  SINTER_VERIFY(h_final > 2.0 * s.max_radius(), InputError,
                "green height " << h_final << " m is smaller than one particle diameter");
  // Placement ranges of the centres: pore formers stay inside their layer's band (by 1.25 r / f, f the
  // compaction ratio, so that they are still inside after the affine compaction, which moves centres
  // but keeps radii, with a quarter radius for the rearrangement); the others may straddle the band
  // edges (not the box planes).
  const double f_compact = h_final / h_place;
  std::vector<double> band_lo(layers.size() + 1, 0.0);
  for (std::size_t l = 0; l < layers.size(); ++l) band_lo[l + 1] = band_lo[l] + h_place * v_keep[l] / keep_total;
  std::vector<double> zlo(s.p.size()), zhi(s.p.size());
  for (std::size_t a = 0; a < s.p.size(); ++a) {
    const std::size_t l = std::size_t(s.p.layer[a]);
    const double r = s.p.radius[a];
    if (is_fugitive(mats, s.p.material[a])) {
      zlo[a] = l == 0 ? r : band_lo[l] + 1.25 * r / f_compact;
      zhi[a] = l + 1 == layers.size() ? h_place - r : band_lo[l + 1] - 1.25 * r / f_compact;
      SINTER_VERIFY(zhi[a] >= zlo[a], InputError,
                    "layer " << l << " is thinner than the diameter of its pore formers (" << 2 * r << " m)");
    } else {
      zlo[a] = std::max(r, band_lo[l]);
      zhi[a] = std::min(h_place - r, band_lo[l + 1]);
      if (zhi[a] < zlo[a]) zhi[a] = zlo[a];
    }
  }
  place_random(s, h_place, zlo, zhi, rng);

  RepulsionLaw law{set.law};
  std::vector<double> softness(s.p.size(), 1.0);
  for (std::size_t a = 0; a < s.p.size(); ++a)
    if (is_fugitive(mats, s.p.material[a])) softness[a] = set.pore_former_stiffness;
  Relaxer relax(s, law, softness, group);
  relax.set_momentum(set.momentum);
  relax.rebuild();
  double top = h_place;
  int sweeps = 0;
  for (int k = 1; k <= set.compaction_steps; ++k) {
    const double h_new = h_place + (h_final - h_place) * double(k) / set.compaction_steps;
    const double f = h_new / top;
    for (auto& x : s.p.x) x.z() *= f;
    top = h_new;
    relax.rebuild();
    relax.reset_momentum();
    for (int it = 0; it < set.relax_iterations; ++it, ++sweeps) relax.sweep(top);
  }
  double overlap = 0.0;
  double worst = relax.measure(top, &overlap);
  for (int it = 0; it < set.final_iterations && worst > set.tolerance; ++it, ++sweeps) {
    relax.sweep(top);
    worst = relax.measure(top, &overlap);
  }
  for (auto& x : s.p.x) {
    x.x() -= set.lx * std::floor(x.x() / set.lx);
    x.y() -= set.ly * std::floor(x.y() / set.ly);
  }
  s.box.top_z = top;
  if (rep) {
    rep->porosity = 1.0 - keep_total / (area * top);
    rep->residual = worst;
    rep->max_overlap = overlap;
    rep->sweeps = sweeps;
    rep->bonded_pairs = relax.bonded_pairs();
    rep->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  return s;
}

std::size_t remove_fugitive(Sample& s, const MaterialTable& mats) {
  std::vector<bool> keep(s.p.size());
  std::size_t removed = 0;
  for (std::size_t a = 0; a < s.p.size(); ++a) {
    keep[a] = !is_fugitive(mats, s.p.material[a]);
    if (!keep[a]) ++removed;
  }
  s.p.filter(keep);
  return removed;
}

}  // namespace sinter
