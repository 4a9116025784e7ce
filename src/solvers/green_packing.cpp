#include "solvers/green_packing.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <map>
#include <unordered_map>
#include <unordered_set>

#include "assembly/cell_list.hpp"
#include "core/error.hpp"
#include "parallel/partition.hpp"
#include "solvers/packing_relaxer.hpp"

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

using packing::Relaxer;

bool is_fugitive(const MaterialTable& m, int mat) { return m.items[std::size_t(mat)].phase == Phase::Fugitive; }


/// A 64-bit seed for stream k of a run seeded with `seed` (splitmix64 of both).
std::uint64_t stream_seed(std::uint64_t seed, std::uint64_t k) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ull * (k + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

/// The spheres placed so far by random sequential addition in [0, lx) × [0, ly) × [0, h] (periodic
/// in x and y), binned by cells of one largest diameter (only the cells that hold one are stored),
/// and the overlap test of a new sphere against them.
class PlacedSpheres {
 public:
  PlacedSpheres(double lx, double ly, double h, double r_max)
      : lx_(lx), ly_(ly), h_(h), nx_(std::max(1, int(lx / (2.0 * r_max)))), ny_(std::max(1, int(ly / (2.0 * r_max)))),
        nz_(std::max(1, int(h / (2.0 * r_max)))) {}
  /// True if a sphere of radius r at x overlaps none of them.
  bool free_at(const Vec3& x, double r) const {
    int cx, cy, cz;
    cell_of(x, cx, cy, cz);
    for (int dz = -1; dz <= 1; ++dz) {
      const int z2 = cz + dz;
      if (z2 < 0 || z2 >= nz_) continue;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const auto it = cells_.find(key(z2, (cy + dy + ny_) % ny_, (cx + dx + nx_) % nx_));
          if (it == cells_.end()) continue;
          for (int b : it->second) {
            Vec3 d = x_[std::size_t(b)] - x;
            d.x() -= lx_ * std::round(d.x() / lx_);
            d.y() -= ly_ * std::round(d.y() / ly_);
            const double rr = r + r_[std::size_t(b)];
            if (d.squaredNorm() < rr * rr) return false;
          }
        }
    }
    return true;
  }
  void add(const Vec3& x, double r) {
    int cx, cy, cz;
    cell_of(x, cx, cy, cz);
    cells_[key(cz, cy, cx)].push_back(int(x_.size()));
    x_.push_back(x);
    r_.push_back(r);
  }

 private:
  void cell_of(const Vec3& x, int& cx, int& cy, int& cz) const {
    cx = std::min(nx_ - 1, int(x.x() / lx_ * nx_));
    cy = std::min(ny_ - 1, int(x.y() / ly_ * ny_));
    cz = std::clamp(int(x.z() / h_ * nz_), 0, nz_ - 1);
  }
  std::int64_t key(int cz, int cy, int cx) const { return (std::int64_t(cz) * ny_ + cy) * nx_ + cx; }
  double lx_, ly_, h_;
  int nx_, ny_, nz_;
  std::unordered_map<std::int64_t, std::vector<int>> cells_;
  std::vector<Vec3> x_;
  std::vector<double> r_;
};

// Random sequential addition of spheres (largest first) into [0,lx)×[0,ly)×[0,h]; the centre of
// particle a goes in [zlo[a], zhi[a]].
void place_random(Sample& s, double h, const std::vector<double>& zlo, const std::vector<double>& zhi, Rng& rng) {
  const std::size_t n = s.p.size();
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](auto a, auto b) { return s.p.radius[a] > s.p.radius[b]; });
  PlacedSpheres placed(s.box.lx, s.box.ly, h, s.max_radius());
  for (std::size_t q = 0; q < n; ++q) {
    const std::size_t a = order[q];
    const double r = s.p.radius[a];
    bool ok = false;
    for (int attempt = 0; attempt < 100000 && !ok; ++attempt) {
      const Vec3 x(rng.uniform(0, s.box.lx), rng.uniform(0, s.box.ly), rng.uniform(zlo[a], zhi[a]));
      if ((ok = placed.free_at(x, r))) {
        s.p.x[a] = x;
        placed.add(x, r);
      }
    }
    SINTER_VERIFY(ok, InputError, "random placement failed: the box is too small for the particles");
  }
}

/// The tiles of the tiled placement: a grid of boxes over [0, lx) × [0, ly) × [0, h], at least one
/// largest diameter wide, of about `per_tile` particles each, an even number along a periodic axis (or one).
/// Tile t = (tz·ny + ty)·nx + tx; its colour (the parities of tx, ty, tz) says in which of 8 phases
/// it is placed: two tiles of one colour are a tile apart, so no particle of one reaches the other.
struct Tiles {
  int nx = 1, ny = 1, nz = 1;
  double wx = 0, wy = 0, wz = 0;  ///< tile size, m
  Tiles(double lx, double ly, double h, double r_max, long n, long per_tile) {
    const double edge = std::max(2.0 * r_max, std::cbrt(lx * ly * h * double(per_tile) / double(std::max(n, 1L))));
    auto count = [&](double len, bool periodic) {
      int k = std::max(1, int(std::floor(len / edge)));
      if (periodic && k > 2 && k % 2) --k;
      return k;
    };
    nx = count(lx, true);
    ny = count(ly, true);
    nz = count(h, false);
    wx = lx / nx;
    wy = ly / ny;
    wz = h / nz;
  }
  int count() const { return nx * ny * nz; }
  int of(const Vec3& x) const {
    const int tx = std::clamp(int(x.x() / wx), 0, nx - 1), ty = std::clamp(int(x.y() / wy), 0, ny - 1);
    const int tz = std::clamp(int(x.z() / wz), 0, nz - 1);
    return (tz * ny + ty) * nx + tx;
  }
  int colour(int t) const { return (t % nx & 1) | ((t / nx) % ny & 1) << 1 | (t / (nx * ny) & 1) << 2; }
  /// The tiles within one tile of t (periodic in x and y), t excluded, ascending.
  std::vector<int> neighbours(int t) const {
    const int tx = t % nx, ty = (t / nx) % ny, tz = t / (nx * ny);
    std::vector<int> out;
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int z2 = tz + dz;
          if (z2 < 0 || z2 >= nz) continue;
          const int u = ((z2 * ny + (ty + dy + ny) % ny) * nx + (tx + dx + nx) % nx);
          if (u != t) out.push_back(u);
        }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
  }
};

/// Random sequential addition tile by tile: the particles of each tile, largest first, at uniform
/// positions inside the tile (and their centre ranges [zlo, zhi]) from the tile's own random stream,
/// the tiles in 8 phases by colour, each phase checking against the particles of its neighbour tiles
/// placed before. `mine` holds this rank's particles of the tiles it owns (tile[a], owner[t]); the
/// positions depend only on the seed, not on how the tiles are split over the ranks (collective).
void place_tiled(Particles& mine, const std::vector<int>& tile, const std::vector<double>& zlo,
                 const std::vector<double>& zhi, const Tiles& tiles, const std::vector<int>& owner, double lx,
                 double ly, double h, double r_max, std::uint64_t seed, const ProcessGroup& group) {
  // The placed particles: this rank's, and copies of its neighbours' in the tiles next to its own.
  PlacedSpheres placed(lx, ly, h, r_max);
  // This rank's tiles and their particles, largest first (then by id).
  std::map<int, std::vector<std::size_t>> own_tiles;
  for (std::size_t a = 0; a < mine.size(); ++a) own_tiles[tile[a]].push_back(a);
  for (int t = 0; t < tiles.count(); ++t)
    if (owner[std::size_t(t)] == group.rank()) own_tiles[t];
  for (auto& [t, list] : own_tiles)
    std::stable_sort(list.begin(), list.end(), [&](auto a, auto b) { return mine.radius[a] > mine.radius[b]; });
  for (int colour = 0; colour < 8; ++colour) {
    fail_together<InputError>(
        group,
        [&] {
          for (const auto& [t, list] : own_tiles) {
            if (tiles.colour(t) != colour) continue;
            Rng rng(stream_seed(seed, std::uint64_t(t)));
            const int tx = t % tiles.nx, ty = (t / tiles.nx) % tiles.ny, tz = t / (tiles.nx * tiles.ny);
            for (std::size_t a : list) {
              const double r = mine.radius[a];
              const double z0 = std::max(zlo[a], tz * tiles.wz), z1 = std::min(zhi[a], (tz + 1) * tiles.wz);
              bool ok = false;
              for (int attempt = 0; attempt < 100000 && !ok; ++attempt) {
                const Vec3 x(tx * tiles.wx + rng.uniform() * tiles.wx, ty * tiles.wy + rng.uniform() * tiles.wy,
                             rng.uniform(z0, std::max(z0, z1)));
                if ((ok = placed.free_at(x, r))) {
                  mine.x[a] = x;
                  placed.add(x, r);
                }
              }
              SINTER_VERIFY(ok, InputError,
                            "random placement failed in tile " << t << ": the box is too small for the particles");
            }
          }
        },
        [&] { throw InputError("random placement failed on another process (its message says where)"); });
    if (group.serial()) continue;
    // The particles just placed go to the owners of the neighbour tiles.
    std::vector<std::vector<char>> out(static_cast<std::size_t>(group.size()));
    for (const auto& [t, list] : own_tiles) {
      if (tiles.colour(t) != colour) continue;
      std::vector<int> to;
      for (int u : tiles.neighbours(t))
        if (owner[std::size_t(u)] != group.rank()) to.push_back(owner[std::size_t(u)]);
      std::sort(to.begin(), to.end());
      to.erase(std::unique(to.begin(), to.end()), to.end());
      for (int q : to)
        for (std::size_t a : list) {
          for (int d = 0; d < 3; ++d) put_bytes(out[std::size_t(q)], mine.x[a][d]);
          put_bytes(out[std::size_t(q)], mine.radius[a]);
        }
    }
    const std::vector<char> got = group.exchange(out);
    for (std::size_t at = 0; at < got.size();) {
      Vec3 x;
      for (int d = 0; d < 3; ++d) x[d] = get_bytes<double>(got, at);
      placed.add(x, get_bytes<double>(got, at));
    }
  }
}

/// Every rank's particles (ids 0..n−1 over all ranks) on every rank, in id order (collective).
Particles gather_in_id_order(const Particles& mine, long n, const ProcessGroup& group) {
  std::vector<std::int64_t> ints;
  std::vector<double> reals;
  for (std::size_t a = 0; a < mine.size(); ++a) {
    ints.insert(ints.end(), {mine.id[a], mine.material[a], mine.species[a], mine.layer[a]});
    reals.insert(reals.end(), {mine.x[a].x(), mine.x[a].y(), mine.x[a].z(), mine.radius[a]});
  }
  const std::vector<std::int64_t> all_ints = group.all_of(ints);
  const std::vector<double> all_reals = group.all_of(reals);
  SINTER_VERIFY(std::int64_t(all_ints.size()) == 4 * n, std::logic_error, "packing: particles lost between ranks");
  Particles whole;
  whole.resize(std::size_t(n));
  for (std::size_t k = 0; k < std::size_t(n); ++k) {
    const std::size_t a = std::size_t(all_ints[4 * k]);
    whole.id[a] = all_ints[4 * k];
    whole.material[a] = int(all_ints[4 * k + 1]);
    whole.species[a] = int(all_ints[4 * k + 2]);
    whole.layer[a] = int(all_ints[4 * k + 3]);
    whole.x[a] = Vec3(all_reals[4 * k], all_reals[4 * k + 1], all_reals[4 * k + 2]);
    whole.radius[a] = all_reals[4 * k + 3];
  }
  return whole;
}

/// The settings a stack packing needs, checked before any draw.
void check_stack_settings(const std::vector<Layer>& layers, const PackingSettings& set) {
  SINTER_VERIFY(set.lx > 0 && set.ly > 0, InputError, "box lateral size must be > 0");
  SINTER_VERIFY(set.porosity > 0 && set.porosity < 1, InputError, "green porosity must be in (0, 1)");
  SINTER_VERIFY(set.initial_porosity > set.porosity && set.initial_porosity < 1, InputError,
                "initial (placement) porosity must be between the green porosity and 1");
  SINTER_VERIFY(!layers.empty(), InputError, "the packing has no layers");
}

/// Keeps this rank's share of a placed sample: equal shares of the particles in order of their
/// placed height (compaction keeps that order roughly, so few pairs join two ranks).
void keep_height_share(Sample& s, const ProcessGroup& group) {
  std::vector<std::size_t> by_z(s.p.size());
  std::iota(by_z.begin(), by_z.end(), 0);
  std::stable_sort(by_z.begin(), by_z.end(), [&](auto a, auto b) { return s.p.x[a].z() < s.p.x[b].z(); });
  std::vector<bool> keep(s.p.size());
  for (std::size_t q = 0; q < by_z.size(); ++q)
    keep[by_z[q]] = int(std::size_t(group.size()) * q / by_z.size()) == group.rank();
  s.p.filter(keep);
}

/// Compacts the placed stack affinely from h_place to h_final (m) in set.compaction_steps increments,
/// relaxing the contacts after each and at the end, and fills the report (collective).
void relax_stack(Sample& s, const MaterialTable& mats, const PackingSettings& set, double mean_r, double r_max,
                 long n, double h_place, double h_final, const ProcessGroup& group, PackingReport* rep,
                 double keep_total, std::chrono::steady_clock::time_point t0) {
  const double area = set.lx * set.ly;
  RepulsionLaw law{set.law};
  std::vector<double> soft_of_material(mats.items.size(), 1.0);
  for (std::size_t m = 0; m < mats.items.size(); ++m)
    if (is_fugitive(mats, int(m))) soft_of_material[m] = set.pore_former_stiffness;
  Relaxer relax(s, law, soft_of_material, mean_r, r_max, n, group);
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
  const long bonded = relax.bonded_pairs(), largest = relax.largest_part();
  relax.drop_ghosts();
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
    rep->bonded_pairs = bonded;
    rep->largest_part = largest;
    rep->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
}

/// The tiled placement of a stack: this rank's particles of the tiles it owns, placed by
/// place_tiled; draw and centre_range are pack_stack_part's draws and centre ranges (collective).
template <class Draw, class Range>
void place_stack_tiled(Sample& s, const PackingSettings& set, double h_place, double r_max, long n, Draw&& draw,
                       Range&& centre_range, const ProcessGroup& group) {
  // Each particle's tile: the one holding a provisional centre drawn uniformly in its range (from
  // a stream of its own), so that the particles go to the tiles as uniform placement would put
  // them; the tiles go to the ranks in consecutive ranges of near-equal particle counts.
  const Tiles tiles(set.lx, set.ly, h_place, r_max, n, std::max(1L, set.tile_particles));
  auto tile_of = [&](Rng& where, double r, int mat, int layer) {
    double lo, hi;
    centre_range(r, mat, layer, lo, hi);
    const double x = where.uniform() * set.lx, y = where.uniform() * set.ly, z = where.uniform(lo, hi);
    return tiles.of(Vec3(x, y, z));
  };
  std::vector<long> per_tile(std::size_t(tiles.count()), 0);
  {
    Rng again(set.seed), where(stream_seed(set.seed, ~0ull));
    draw(again, [&](std::int64_t, double r, int mat, int, int l) { ++per_tile[std::size_t(tile_of(where, r, mat, l))]; });
  }
  std::vector<int> owner(per_tile.size());
  long before = 0;
  for (std::size_t t = 0; t < per_tile.size(); ++t) {
    const double mid = double(before) + 0.5 * double(per_tile[t]);
    owner[t] = std::min(group.size() - 1, int(mid * group.size() / double(n)));
    before += per_tile[t];
  }
  std::vector<int> tile;
  std::vector<double> zlo, zhi;
  Rng last(set.seed), where(stream_seed(set.seed, ~0ull));
  draw(last, [&](std::int64_t id, double r, int mat, int spec, int l) {
    const int t = tile_of(where, r, mat, l);
    if (owner[std::size_t(t)] != group.rank()) return;
    s.p.add(id, Vec3::Zero(), r, mat, spec, l);
    tile.push_back(t);
    zlo.push_back(0.0);
    zhi.push_back(0.0);
    centre_range(r, mat, l, zlo.back(), zhi.back());
  });
  place_tiled(s.p, tile, zlo, zhi, tiles, owner, set.lx, set.ly, h_place, r_max, set.seed, group);
}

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
                  PackingReport* rep, const ProcessGroup& group, PackingSums* sums) {
  PackingSums sum;
  Sample s = pack_stack_part(layers, mats, set, rep, &sum, group);
  if (!group.serial()) s.p = gather_in_id_order(s.p, sum.particles, group);
  if (sums) *sums = sum;
  return s;
}

Sample pack_stack_part(const std::vector<Layer>& layers, const MaterialTable& mats, const PackingSettings& set,
                       PackingReport* rep, PackingSums* sums, const ProcessGroup& group) {
  auto t0 = std::chrono::steady_clock::now();
  check_stack_settings(layers, set);
  const bool tiled = set.placement == Placement::Tiled;
  Sample s;
  s.box.lx = set.lx;
  s.box.ly = set.ly;
  s.box.periodic_xy = true;
  const double area = set.lx * set.ly;
  const std::vector<std::vector<long>> all_counts = stack_counts(layers, mats, set);
  for (std::size_t l = 0; l < layers.size(); ++l)
    for (std::size_t k = 0; k < layers[l].species.size(); ++k)
      SINTER_VERIFY(all_counts[l][k] > 0, InputError,
                    "species \"" << layers[l].species[k].name << "\" of layer " << l
                                  << " would get no particle: the layer is too small for its share");
  // The particles' draws in id order, each passed to visit(id, r, material, species, layer). A
  // sequential placement keeps them all (every rank); a tiled one draws them three times, keeping
  // only sums, counts, and at last this rank's tiles' particles, so no rank holds the whole sample.
  auto draw = [&](Rng& rng, auto&& visit) {
    std::int64_t id = 0;
    int species_offset = 0;
    for (std::size_t l = 0; l < layers.size(); ++l) {
      const Layer& layer = layers[l];
      for (std::size_t k = 0; k < layer.species.size(); ++k)
        for (long q = 0; q < all_counts[l][k]; ++q)
          visit(id++, 0.5 * layer.species[k].draw_diameter(rng), layer.species[k].material, species_offset + int(k),
                int(l));
      species_offset += int(layer.species.size());
    }
  };
  std::vector<double> v_keep(layers.size(), 0.0), v_all(layers.size(), 0.0);
  PackingSums sum;
  for (const auto& c : all_counts) {
    sum.species_particles.insert(sum.species_particles.end(), c.begin(), c.end());
    sum.species_volume.resize(sum.species_particles.size(), 0.0);
  }
  auto tally = [&](std::int64_t, double r, int mat, int spec, int l) {
    const double v = 4.0 / 3.0 * M_PI * r * r * r;
    sum.species_volume[std::size_t(spec)] += v;
    v_all[std::size_t(l)] += v;
    sum.volume += v;
    if (!is_fugitive(mats, mat)) {
      v_keep[std::size_t(l)] += v;
      sum.kept_radius += r;
      ++sum.kept;
    }
    sum.radius += r;
    sum.max_radius = std::max(sum.max_radius, r);
    ++sum.particles;
  };
  Rng rng(set.seed);
  if (tiled) {
    draw(rng, tally);
  } else {
    draw(rng, [&](std::int64_t id, double r, int mat, int spec, int l) {
      s.p.add(id, Vec3::Zero(), r, mat, spec, l);
      tally(id, r, mat, spec, l);
    });
  }
  for (std::size_t l = 0; l < layers.size(); ++l)
    SINTER_VERIFY(v_keep[l] > 0, InputError, "layer " << l << " has no non-fugitive particles");
  const long n = sum.particles;
  const double r_max = sum.max_radius;
  if (sums) *sums = sum;
  SINTER_VERIFY(n > 0, InputError, "the packing has no particles");
  SINTER_VERIFY(2.0 * r_max * 3.0 <= std::min(set.lx, set.ly), InputError,
                "box lateral size must be at least 3 largest-particle diameters");
  const double mean_r = sum.radius / double(n);  // Sample::mean_radius of the whole: the same sum, in id order
  // Each layer's band is proportional to the volume that stays, so that one affine compaction of
  // the whole stack brings every layer to the green porosity (after pore-former removal).
  double keep_total = 0.0;
  for (double v : v_keep) keep_total += v;
  const double h_final = keep_total / ((1 - set.porosity) * area);
  double h_place = h_final;
  for (std::size_t l = 0; l < layers.size(); ++l) {
    const double w = v_keep[l] / keep_total;
    h_place = std::max(h_place, v_all[l] / ((1 - set.initial_porosity) * area * w));
    // Beyond random close packing only if soft pore formers take the overlap (docs/physics.md §3: the target is
    // met after their removal, so a pore-former-rich layer is denser than RCP before it).
    const double limit = v_all[l] > v_keep[l] * (1 + 1e-9) ? 0.80 : 0.74;
    SINTER_VERIFY(v_all[l] / (area * h_final * w) < limit, InputError,
                  "impossible green porosity " << set.porosity << ": the solid of layer " << l
                                               << " (with pore formers) would fill "
                                               << v_all[l] / (area * h_final * w) << " of its thickness");
  }
  SINTER_VERIFY(h_final > 2.0 * r_max, InputError, "green height " << h_final << " m is smaller than one particle diameter");
  // Placement ranges of the centres: pore formers stay inside their layer's band (by 1.25 r / f, f the
  // compaction ratio, so that they are still inside after the affine compaction, which moves centres
  // but keeps radii, with a quarter radius for the rearrangement); the others may straddle the band
  // edges (not the box planes).
  const double f_compact = h_final / h_place;
  std::vector<double> band_lo(layers.size() + 1, 0.0);
  for (std::size_t l = 0; l < layers.size(); ++l) band_lo[l + 1] = band_lo[l] + h_place * v_keep[l] / keep_total;
  auto centre_range = [&](double r, int mat, int layer, double& lo, double& hi) {
    const std::size_t l = std::size_t(layer);
    if (is_fugitive(mats, mat)) {
      lo = l == 0 ? r : band_lo[l] + 1.25 * r / f_compact;
      hi = l + 1 == layers.size() ? h_place - r : band_lo[l + 1] - 1.25 * r / f_compact;
      SINTER_VERIFY(hi >= lo, InputError,
                    "layer " << l << " is thinner than the diameter of its pore formers (" << 2 * r << " m)");
    } else {
      lo = std::max(r, band_lo[l]);
      hi = std::min(h_place - r, band_lo[l + 1]);
      if (hi < lo) hi = lo;
    }
  };
  if (!tiled) {
    std::vector<double> zlo(s.p.size()), zhi(s.p.size());
    for (std::size_t a = 0; a < s.p.size(); ++a) centre_range(s.p.radius[a], s.p.material[a], s.p.layer[a], zlo[a], zhi[a]);
    place_random(s, h_place, zlo, zhi, rng);
    if (!group.serial()) keep_height_share(s, group);
  } else {
    place_stack_tiled(s, set, h_place, r_max, n, draw, centre_range, group);
  }

  relax_stack(s, mats, set, mean_r, r_max, n, h_place, h_final, group, rep, keep_total, t0);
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
