#include "analysis/microstructure.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "core/error.hpp"
#include "parallel/partition.hpp"

namespace sinter {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double sphere_volume(double r) { return 4.0 / 3.0 * M_PI * r * r * r; }
double cap_area(double r, double a) { return 2.0 * M_PI * r * (r - std::sqrt(std::max(0.0, r * r - a * a))); }

/// Pore formers are pore: the analysis skips fugitive particles.
std::vector<bool> fugitive_mask(const Sample& s, const MaterialTable& mats) {
  std::vector<bool> skip(s.p.size(), false);
  for (std::size_t k = 0; k < s.p.size(); ++k)
    skip[k] = mats.items[std::size_t(s.p.material[k])].phase == Phase::Fugitive;
  return skip;
}

/// Centre separation x_j − x_i (minimum image when periodic).
Vec3 separation(const Sample& s, int i, int j) {
  Vec3 d = s.p.x[std::size_t(j)] - s.p.x[std::size_t(i)];
  if (s.box.periodic_xy) {
    d.x() -= s.box.lx * std::round(d.x() / s.box.lx);
    d.y() -= s.box.ly * std::round(d.y() / s.box.ly);
  }
  return d;
}

struct Size {
  double height, ex, ey;
};

Size sample_size(const Sample& s, const std::vector<bool>& skip, const ProcessGroup& group) {
  const ProcessGroup over = share_group(s, group);
  const std::size_t own = std::size_t(owned_count(s));
  const Region b = whole_bounds(surface_bounds(s, [&](std::size_t k) { return k < own && !skip[k]; }), over);
  double h = s.box.top == TopMode::Plate ? s.box.top_z : column_top_height(s, skip, 2.0 * s.mean_radius(), over);
  if (s.box.bottom_free) h -= column_bottom_height(s, skip, 2.0 * s.mean_radius(), over);
  return {h, b.hi.x() - b.lo.x(), b.hi.y() - b.lo.y()};
}

/// Mean diameter and diameter moments of the analysed particles.
struct Diameters {
  double mean = 0.0, sauter = 0.0, small = 0.0;
};

Diameters diameters(const Sample& s, const std::vector<bool>& skip, const ProcessGroup& group) {
  const ProcessGroup over = share_group(s, group);
  double s1 = 0, s2 = 0, s3 = 0;
  long n = 0;
  std::map<int, std::pair<double, long>> per_species;
  for (std::size_t k = 0; k < std::size_t(owned_count(s)); ++k) {
    if (skip[k]) continue;
    const double d = 2.0 * s.p.radius[k];
    s1 += d;
    s2 += d * d;
    s3 += d * d * d;
    ++n;
    auto& e = per_species[s.p.species[k]];
    e.first += d;
    ++e.second;
  }
  if (!over.serial()) {  // a share: the sums of every rank, per species on the dense range of species
    int species = 0;
    for (const auto& [sp, e] : per_species) species = std::max(species, sp + 1);
    species = int(over.max(double(species)));
    std::vector<double> sums{s1, s2, s3, double(n)};
    for (int sp = 0; sp < species; ++sp) {
      const auto it = per_species.find(sp);
      sums.push_back(it == per_species.end() ? 0.0 : it->second.first);
      sums.push_back(it == per_species.end() ? 0.0 : double(it->second.second));
    }
    over.sum_in_place(sums);
    s1 = sums[0];
    s2 = sums[1];
    s3 = sums[2];
    n = long(sums[3]);
    per_species.clear();
    for (int sp = 0; sp < species; ++sp)
      if (sums[std::size_t(5 + 2 * sp)] > 0) per_species[sp] = {sums[std::size_t(4 + 2 * sp)], long(sums[std::size_t(5 + 2 * sp)])};
  }
  Diameters out;
  SINTER_VERIFY(n > 0, InputError, "nothing to analyse: the state has no (non-fugitive) particles");
  out.mean = s1 / double(n);
  out.sauter = s3 / s2;
  out.small = 1e300;
  for (const auto& [sp, e] : per_species) out.small = std::min(out.small, e.first / double(e.second));
  return out;
}

struct Stats {
  double n = 0, sum = 0, sum2 = 0;
  void add(double v) {
    n += 1;
    sum += v;
    sum2 += v * v;
  }
  double mean() const { return n > 0 ? sum / n : 0.0; }
  double std() const { return n > 1 ? std::sqrt(std::max(0.0, (sum2 - sum * sum / n) / (n - 1))) : 0.0; }
};

}  // namespace

namespace {
/// A column's extreme surface height as it travels to the rank that merges the column.
struct ColumnRecord {
  long kx, ky;
  double z;
};

/// Mean over lateral columns of the highest (top) or lowest particle surface in each column. For a
/// share (over not serial) each column's extremes go to one rank (by the column's key), which merges
/// them; the means of the ranks' columns are then summed.
double column_surface(const Sample& s, const std::vector<bool>& skip, double column, bool top,
                      const ProcessGroup& over = ProcessGroup()) {
  std::map<std::pair<long, long>, double> ext;
  auto merge = [&](const std::pair<long, long>& key, double z) {
    auto it = ext.find(key);
    if (it == ext.end()) ext.emplace(key, z);
    else it->second = top ? std::max(it->second, z) : std::min(it->second, z);
  };
  if (!over.serial()) {
    const int P = over.size();
    std::vector<std::vector<char>> send(static_cast<std::size_t>(P));
    for (std::size_t k = 0; k < std::size_t(s.share.n_owned); ++k) {
      if (!skip.empty() && skip[k]) continue;
      merge({long(std::floor(s.p.x[k].x() / column)), long(std::floor(s.p.x[k].y() / column))},
            top ? s.p.x[k].z() + s.p.radius[k] : s.p.x[k].z() - s.p.radius[k]);
    }
    for (const auto& [key, z] : ext) {
      const unsigned long h = (unsigned long)(key.first) * 73856093UL ^ (unsigned long)(key.second) * 19349663UL;
      put_bytes(send[std::size_t(h % unsigned(P))], ColumnRecord{key.first, key.second, z});
    }
    const std::vector<char> got = over.exchange(send);
    ext.clear();
    for (std::size_t at = 0; at < got.size();) {
      const auto c = get_bytes<ColumnRecord>(got, at);
      merge({c.kx, c.ky}, c.z);
    }
    double sum = 0.0;
    for (const auto& [key, z] : ext) sum += z;
    const double columns = over.sum(double(ext.size()));
    return columns > 0 ? over.sum(sum) / columns : 0.0;
  }
  for (std::size_t k = 0; k < s.p.size(); ++k) {
    if (!skip.empty() && skip[k]) continue;
    const auto key = std::make_pair(long(std::floor(s.p.x[k].x() / column)), long(std::floor(s.p.x[k].y() / column)));
    const double z = top ? s.p.x[k].z() + s.p.radius[k] : s.p.x[k].z() - s.p.radius[k];
    auto it = ext.find(key);
    if (it == ext.end()) ext.emplace(key, z);
    else it->second = top ? std::max(it->second, z) : std::min(it->second, z);
  }
  double sum = 0.0;
  for (const auto& [key, z] : ext) sum += z;
  return ext.empty() ? 0.0 : sum / double(ext.size());
}
}  // namespace

double column_top_height(const Sample& s, const std::vector<bool>& skip, double column, const ProcessGroup& group) {
  return column_surface(s, skip, column, true, share_group(s, group));
}

double column_bottom_height(const Sample& s, const std::vector<bool>& skip, double column, const ProcessGroup& group) {
  return column_surface(s, skip, column, false, share_group(s, group));
}

double e8_porosity(double eps_i, double delta_v, double phi_nio) { return eps_i + delta_v * (1.0 - eps_i) * phi_nio; }

double e11_coordination_form(double eps, double eps0, double z, double phi, double r) {
  const double ratio = std::cbrt((1.0 - eps0) / (1.0 - eps));
  return 3.0 * (1.0 - eps) * z * phi * (1.0 - phi) / (r * r) * std::sqrt(std::max(0.0, 1.0 - ratio));
}

double e11_thickness_form(double eps, double thickness_ratio, double phi, double d) {
  return 72.0 * (1.0 - eps) / (d * d) * phi * (1.0 - phi) * std::sqrt(std::max(0.0, 1.0 - thickness_ratio));
}

namespace {
/// The interfaces of centres (z, layer) (layer_interfaces).
std::vector<double> interfaces_of(const std::vector<std::pair<double, int>>& zl) {
  int nl = 0;
  for (const auto& [z, layer] : zl) nl = std::max(nl, layer + 1);
  std::vector<double> out;
  for (int l = 0; l + 1 < nl; ++l) {
    // Candidates sorted by z; +1 for a layer-l centre, −1 for a layer-(l+1) centre.
    std::vector<std::pair<double, int>> c;
    for (const auto& [z, layer] : zl)
      if (layer == l || layer == l + 1) c.emplace_back(z, layer == l ? 1 : -1);
    std::sort(c.begin(), c.end());
    // Misclassified count for a cut after position p: (upper particles below) + (lower particles above).
    long lower_total = 0;
    for (const auto& e : c) lower_total += e.second > 0;
    long best = lower_total, upper_below = 0, lower_below = 0;
    std::size_t best_p = 0;  // cut before element best_p
    for (std::size_t p = 0; p < c.size(); ++p) {
      if (c[p].second > 0) ++lower_below;
      else ++upper_below;
      const long miss = upper_below + (lower_total - lower_below);
      if (miss < best) {
        best = miss;
        best_p = p + 1;
      }
    }
    if (c.empty()) out.push_back(0.0);
    else if (best_p == 0) out.push_back(c.front().first);
    else if (best_p >= c.size()) out.push_back(c.back().first);
    else out.push_back(0.5 * (c[best_p - 1].first + c[best_p].first));
  }
  return out;
}
}  // namespace

namespace {
/// The interface between layers l and l + 1 of a share's whole sample, exactly as interfaces_of
/// finds it, without gathering every centre (collective). Of the centres sorted by z, those below
/// the lowest layer-(l+1) centre a are all of layer l, and those above the highest layer-l centre
/// b all of layer l + 1: in the scan the misclassified count falls strictly through the first run
/// and rises through the last, so only the band [a, b] (gathered: the zone where the layers
/// interpenetrate, a few particle diameters) and the centres next to it decide the cut.
double share_interface(const std::vector<std::pair<double, int>>& zl, int l, const ProcessGroup& group) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  double a = inf, b = -inf, lo = inf, hi = -inf;
  long lower = 0, upper = 0;
  for (const auto& [z, layer] : zl) {
    if (layer != l && layer != l + 1) continue;
    lo = std::min(lo, z);
    hi = std::max(hi, z);
    if (layer == l) {
      ++lower;
      b = std::max(b, z);
    } else {
      ++upper;
      a = std::min(a, z);
    }
  }
  a = group.min(a);
  b = group.max(b);
  lo = group.min(lo);
  hi = group.max(hi);
  lower = group.sum(lower);
  upper = group.sum(upper);
  if (lower + upper == 0) return 0.0;
  // The first run: layer-l centres below a (k0 of them, the highest at `prev`); the band; the first
  // layer-(l+1) centre above b (`next`).
  long k0 = 0;
  double prev = -inf, next = inf;
  std::vector<double> band;
  for (const auto& [z, layer] : zl) {
    if (layer != l && layer != l + 1) continue;
    if (layer == l && z < a) {
      ++k0;
      prev = std::max(prev, z);
    } else if (z >= a && z <= b) {
      band.insert(band.end(), {z, layer == l ? 1.0 : -1.0});
    } else if (layer == l + 1 && z > b) {
      next = std::min(next, z);
    }
  }
  k0 = group.sum(k0);
  prev = group.max(prev);
  next = group.min(next);
  const std::vector<double> all = group.all_of(band);
  std::vector<std::pair<double, int>> c;
  for (std::size_t q = 0; q + 1 < all.size(); q += 2) c.emplace_back(all[q], int(all[q + 1]));
  std::sort(c.begin(), c.end());
  // The serial scan: through the first run the count falls at every centre, so the best cut is
  // after it; then the band decides.
  long best = lower, lower_below = k0, upper_below = 0;
  long best_p = 0;
  if (k0 > 0) {
    best = lower - k0;
    best_p = k0;
  }
  for (std::size_t q = 0; q < c.size(); ++q) {
    if (c[q].second > 0) ++lower_below;
    else ++upper_below;
    const long miss = upper_below + (lower - lower_below);
    if (miss < best) {
      best = miss;
      best_p = k0 + long(q) + 1;
    }
  }
  const long total = lower + upper;
  auto z_at = [&](long p) {  // the p-th centre in z order (p in [k0 − 1, k0 + band])
    if (p < k0) return prev;
    if (p < k0 + long(c.size())) return c[std::size_t(p - k0)].first;
    return next;
  };
  if (best_p == 0) return lo;
  if (best_p >= total) return hi;
  return 0.5 * (z_at(best_p - 1) + z_at(best_p));
}
}  // namespace

std::vector<double> layer_interfaces(const Sample& s, const std::vector<bool>& skip, const ProcessGroup& group) {
  const bool share = s.share.active && !group.serial();
  const std::size_t n = share ? std::size_t(s.share.n_owned) : s.p.size();
  std::vector<std::pair<double, int>> zl;
  for (std::size_t k = 0; k < n; ++k)
    if (!skip[k]) zl.emplace_back(s.p.x[k].z(), s.p.layer[k]);
  if (!share) return interfaces_of(zl);
  int nl = 0;
  for (const auto& [z, layer] : zl) nl = std::max(nl, layer + 1);
  nl = int(group.max(double(nl)));
  std::vector<double> out;
  for (int l = 0; l + 1 < nl; ++l) out.push_back(share_interface(zl, l, group));
  return out;
}

LayeredPorosity layered_porosity(const Sample& s, const Region& reg, double voxel, int n_layers, double margin,
                                 PorosityMeter& meter, const std::vector<bool>& skip_in) {
  const std::vector<bool> skip = skip_in.empty() ? std::vector<bool>(s.p.size(), false) : skip_in;
  LayeredPorosity out;
  auto porosity_of = [&](const Region& r) { return r.has_volume() ? meter.porosity(s, r, voxel, skip) : kNaN; };
  auto volumes_of = [&](const Region& r) {
    return r.has_volume() ? particle_volume_porosity(s, r, skip, meter.group()) : kNaN;
  };
  out.total = porosity_of(reg);
  out.total_volumes = volumes_of(reg);
  out.interfaces = layer_interfaces(s, skip, meter.group());
  out.interfaces.resize(std::size_t(std::max(0, n_layers - 1)), reg.hi.z());
  out.z_bounds = {reg.lo.z()};
  for (double z : out.interfaces) out.z_bounds.push_back(std::clamp(z, reg.lo.z(), reg.hi.z()));
  out.z_bounds.push_back(reg.hi.z());
  for (int l = 0; l < n_layers; ++l) {
    Region r = reg;
    r.lo.z() = out.z_bounds[std::size_t(l)];
    r.hi.z() = out.z_bounds[std::size_t(l) + 1];
    if (!s.box.periodic_xy) {
      const std::size_t own = s.share.active ? std::size_t(s.share.n_owned) : s.p.size();
      const Region b = whole_bounds(
          surface_bounds(s, [&](std::size_t k) { return k < own && !skip[k] && s.p.layer[k] == l; }),
          share_group(s, meter.group()));
      r.lo.x() = b.lo.x() + margin;
      r.lo.y() = b.lo.y() + margin;
      r.hi.x() = b.hi.x() - margin;
      r.hi.y() = b.hi.y() - margin;
    }
    out.layer.push_back(porosity_of(r));
    out.layer_volumes.push_back(volumes_of(r));
  }
  return out;
}

GreenReference green_reference(const Sample& green, const MaterialTable& mats, const AnalysisSettings& set,
                               const ProcessGroup& group) {
  const std::vector<bool> skip = fugitive_mask(green, mats);
  const Size sz = sample_size(green, skip, group);
  const Diameters dia = diameters(green, skip, group);
  GreenReference g;
  g.height = sz.height;
  g.column_height = column_top_height(green, skip, 2.0 * green.mean_radius(), group);
  g.extent_x = sz.ex;
  g.extent_y = sz.ey;
  const double margin = set.lateral_margin * 2.0 * green.max_radius();
  const Region reg = measuring_region(green, margin, margin, group);
  PorosityMeter meter;
  meter.set_group(group);
  g.porosity = meter.porosity(green, reg, dia.mean / set.voxels_per_diameter, skip);
  return g;
}

MicrostructureReport analyze_microstructure(const Sample& s, const ContactNetwork& net, const MaterialTable& mats,
                                            const AnalysisSettings& set, const GreenReference* green,
                                            const ProcessGroup& group) {
  MicrostructureReport rep;
  const std::size_t n = s.p.size();
  // Split over the ranks: the voxel layers by slabs (exact counts), the particle and bond sums by the
  // owner of the particle (of a bond's first particle). Of a whole sample (every rank holds it) the
  // clusters are found on every rank; of a share (Sample::share) each rank sums over its own
  // particles and the contacts it counts (counts_here), and the clusters are joined across ranks.
  const bool share = s.share.active && !group.serial();
  const ProcessGroup over = share_group(s, group);  // what whole-sample counts are summed over
  const NodeRange own = share ? NodeRange{0, s.share.n_owned} : group.owned_particles(int(n));
  const std::size_t n_own = std::size_t(owned_count(s));
  const std::vector<bool> skip = fugitive_mask(s, mats);
  const Diameters dia = diameters(s, skip, group);
  rep.mean_diameter = dia.mean;
  rep.sauter_diameter = dia.sauter;
  rep.small_diameter = dia.small;
  for (std::size_t k = 0; k < n_own; ++k) rep.particles += !skip[k];
  rep.particles = over.sum(rep.particles);

  // Sample size and shrinkage.
  const Size sz = sample_size(s, skip, group);
  rep.height = sz.height;
  rep.extent_x = sz.ex;
  rep.extent_y = sz.ey;
  if (green) {
    rep.green = *green;
    const double h0 = s.box.top == TopMode::Plate ? green->height : green->column_height;
    rep.shrink_z = 1.0 - sz.height / h0;
    rep.shrink_x = 1.0 - sz.ex / green->extent_x;
    rep.shrink_y = 1.0 - sz.ey / green->extent_y;
  } else {
    rep.shrink_z = rep.shrink_x = rep.shrink_y = kNaN;
  }

  // Porosity on one grid that also tiles the z-profile slabs exactly.
  const double margin = set.lateral_margin * 2.0 * s.max_radius();
  rep.region = measuring_region(s, margin, margin, group);
  const Region& reg = rep.region;
  const Vec3 ext = reg.hi - reg.lo;
  rep.voxel = dia.mean / set.voxels_per_diameter;
  const double slab = set.slab_thickness > 0 ? set.slab_thickness : dia.small;
  const int nslabs = std::max(1, int(std::lround(ext.z() / slab)));
  const int per_slab = std::max(1, int(std::ceil(ext.z() / nslabs / rep.voxel)));
  const int nx = std::max(1, int(std::ceil(ext.x() / rep.voxel))), ny = std::max(1, int(std::ceil(ext.y() / rep.voxel)));
  const int nz = nslabs * per_slab;
  const double dz = ext.z() / nz;
  PorosityMeter meter;
  meter.set_group(group);
  const std::vector<std::size_t> layer_solid = meter.solid_per_layer(s, reg, nx, ny, nz, skip);
  const double per_layer_voxels = double(nx) * ny;
  std::size_t filled = 0;
  for (std::size_t c : layer_solid) filled += c;
  rep.porosity = 1.0 - double(filled) / (per_layer_voxels * nz);
  {
    const int cx = std::max(1, (nx + 1) / 2), cy = std::max(1, (ny + 1) / 2), cz = std::max(1, (nz + 1) / 2);
    std::size_t cf = 0;
    for (std::size_t c : meter.solid_per_layer(s, reg, cx, cy, cz, skip)) cf += c;
    const double coarse = 1.0 - double(cf) / (double(cx) * cy * cz);
    rep.porosity_error = std::abs(rep.porosity - coarse) / 3.0;
  }
  for (int k = 0; k < nslabs; ++k) {
    std::size_t f = 0;
    for (int q = 0; q < per_slab; ++q) f += layer_solid[std::size_t(k * per_slab + q)];
    rep.profile.push_back({reg.lo.z() + k * per_slab * dz, reg.lo.z() + (k + 1) * per_slab * dz,
                           1.0 - double(f) / (per_layer_voxels * per_slab)});
  }
  int n_layers = 0;
  for (std::size_t k = 0; k < n_own; ++k)
    if (!skip[k]) n_layers = std::max(n_layers, s.p.layer[k] + 1);
  n_layers = int(over.max(double(n_layers)));
  if (n_layers > 1) {
    const LayeredPorosity lp = layered_porosity(s, reg, rep.voxel, n_layers, margin, meter, skip);
    const std::vector<double>& bounds = lp.z_bounds;
    for (int l = 0; l < n_layers; ++l) {
      LayerPorosity lay;
      lay.layer = l;
      lay.z_lo = bounds[std::size_t(l)];
      lay.z_hi = bounds[std::size_t(l) + 1];
      lay.porosity = lp.layer[std::size_t(l)];
      for (std::size_t k = 0; k < n_own; ++k) lay.particles += !skip[k] && s.p.layer[k] == l;
      lay.particles = over.sum(lay.particles);
      rep.layers.push_back(lay);
    }
    for (auto& slab : rep.profile) {
      const double mid = 0.5 * (slab.z_lo + slab.z_hi);
      for (std::size_t l = 0; l + 1 < bounds.size(); ++l)
        if (mid >= bounds[l]) slab.layer = int(l);
    }
  }

  // Bonds, per-particle region membership, phases.
  const std::vector<Bond> bonds = analysis_bonds(s, net, skip);
  std::vector<char> in_region(n, 0);
  std::vector<Phase> phase_of(n);
  for (std::size_t k = 0; k < n; ++k) {
    in_region[k] = !skip[k] && (s.box.periodic_xy ? s.p.x[k].z() >= reg.lo.z() && s.p.x[k].z() < reg.hi.z()
                                                   : reg.contains(s.p.x[k]));
    if (k < n_own) rep.particles_in_region += in_region[k];
    phase_of[k] = mats.items[std::size_t(s.p.material[k])].phase;
  }
  rep.particles_in_region = over.sum(rep.particles_in_region);
  auto is_ei = [&](int i, int j) {
    const Phase a = phase_of[std::size_t(i)], b = phase_of[std::size_t(j)];
    return (a == Phase::Electronic && b == Phase::Ionic) || (a == Phase::Ionic && b == Phase::Electronic);
  };

  // Percolation: clusters per phase, boundary contact by distance (and by plane bonds).
  BoundaryContact touch;
  touch.bottom.assign(n, 0);
  touch.top.assign(n, 0);
  const double near = set.plane_distance * dia.mean;
  const double top_depth = s.box.top == TopMode::Plate ? near : set.free_top_depth * dia.mean;
  // A free bottom (reduction: no substrate) is treated like a free top: its mean column surface.
  const double bottom_z = s.box.bottom_free ? column_bottom_height(s, skip, 2.0 * s.mean_radius(), group) : 0.0;
  const double bottom_depth = s.box.bottom_free ? set.free_top_depth * dia.mean : near;
  const double top_z = bottom_z + sz.height;
  for (std::size_t k = 0; k < n; ++k) {
    if (skip[k]) continue;
    touch.bottom[k] = s.p.x[k].z() - s.p.radius[k] <= bottom_z + bottom_depth;
    touch.top[k] = s.p.x[k].z() + s.p.radius[k] >= top_z - top_depth;
  }
  const PhaseClusters pc =
      share ? find_clusters(s, phase_of, bonds, touch, skip, group) : find_clusters(n, phase_of, bonds, touch, skip);
  for (Phase ph : {Phase::Electronic, Phase::Ionic, Phase::Inert}) {
    const PhasePercolation pp =
        share ? phase_percolation(ph, s, pc, group) : phase_percolation(ph, phase_of, s.p.radius, pc, skip);
    if (pp.particles > 0) rep.percolation.push_back(pp);
  }
  // The rank where a bond's sums count: the owner of its first particle (whole sample), or of its
  // particle with the lowest global node (share; a plane bond's particle).
  auto counted = [&](const Bond& b) {
    if (!share) return own.contains(b.i);
    return b.kind == ContactKind::Pair ? counts_here(s, b.i, b.j) : b.i < s.share.n_owned;
  };

  // Surface (E9), TPB, contact statistics.
  double area = 0.0, volume = 0.0, elec_v = 0.0, ion_v = 0.0;
  for (std::size_t k = std::size_t(own.begin); k < std::size_t(own.end); ++k) {
    if (!in_region[k]) continue;
    const double r = s.p.radius[k];
    area += 4.0 * M_PI * r * r;
    volume += sphere_volume(r);
    if (phase_of[k] == Phase::Electronic) elec_v += sphere_volume(r);
    if (phase_of[k] == Phase::Ionic) ion_v += sphere_volume(r);
  }
  std::vector<long> coord(n, 0);
  double tpb = 0.0, tpb_active = 0.0;
  Stats bond_a, bond_ar;
  std::map<std::pair<int, int>, std::pair<Stats, Stats>> per_pair;  // (a, a/R)
  std::map<std::pair<int, int>, double> per_pair_tpb;
  for (const Bond& b : bonds) {
    const std::size_t i = std::size_t(b.i);
    const double ri = s.p.radius[i];
    if (b.kind == ContactKind::Pair) {  // every rank counts every particle's contacts
      ++coord[i];
      ++coord[std::size_t(b.j)];
    }
    if (!counted(b)) continue;
    if (b.kind != ContactKind::Pair) {
      const double dist = b.kind == ContactKind::Bottom ? s.p.x[i].z() : s.box.top_z - s.p.x[i].z();
      if (!in_region[i]) continue;
      ++rep.plane_contacts;
      area -= cap_area(ri, b.a);
      area += 2.0 * M_PI * b.a * std::max(0.0, dist - std::sqrt(std::max(0.0, ri * ri - b.a * b.a)));
      continue;
    }
    const std::size_t j = std::size_t(b.j);
    const double rj = s.p.radius[j];
    if (in_region[i]) area -= cap_area(ri, b.a);
    if (in_region[j]) area -= cap_area(rj, b.a);
    const Vec3 d = separation(s, b.i, b.j);
    const double dn = d.norm();
    const double xi = dn > 0 ? (dn * dn + ri * ri - rj * rj) / (2.0 * dn) : 0.0;
    // A periodic sample's region is the whole box in x and y: only z can put a contact outside.
    const Vec3 point = s.p.x[i] + (dn > 0 ? Vec3(d * (xi / dn)) : Vec3(Vec3::Zero()));
    if (s.box.periodic_xy ? (point.z() < reg.lo.z() || point.z() >= reg.hi.z()) : !reg.contains(point)) continue;
    ++rep.pair_contacts;
    area += 2.0 * M_PI * b.a * neck_length(ri, rj, dn, b.a);
    const double ar = b.a / std::min(ri, rj);
    bond_a.add(b.a);
    bond_ar.add(ar);
    const int ma = std::min(s.p.material[i], s.p.material[j]), mb = std::max(s.p.material[i], s.p.material[j]);
    auto& st = per_pair[{ma, mb}];
    st.first.add(b.a);
    st.second.add(ar);
    if (is_ei(b.i, b.j)) {
      const double len = 2.0 * M_PI * b.a;
      tpb += len;
      per_pair_tpb[{ma, mb}] += len;
      const std::size_t e = phase_of[i] == Phase::Electronic ? i : j, io = e == i ? j : i;
      if (pc.reaches_top[std::size_t(pc.cluster[e])] && pc.reaches_bottom[std::size_t(pc.cluster[io])])
        tpb_active += 2.0 * M_PI * b.a;
    }
  }
  {
    std::vector<double> sums{area, volume, elec_v, ion_v, tpb, tpb_active, bond_a.n, bond_a.sum, bond_a.sum2,
                             bond_ar.n, bond_ar.sum, bond_ar.sum2};
    std::vector<long> counts{rep.pair_contacts, rep.plane_contacts};
    // Per material pair, on the dense grid of pairs so that every rank sums the same entries.
    const int nm = int(mats.size());
    for (int ma = 0; ma < nm; ++ma)
      for (int mb = ma; mb < nm; ++mb) {
        const auto it = per_pair.find({ma, mb});
        const Stats none;
        const Stats& x = it == per_pair.end() ? none : it->second.first;
        const Stats& y = it == per_pair.end() ? none : it->second.second;
        const auto tt = per_pair_tpb.find({ma, mb});
        for (double v : {x.n, x.sum, x.sum2, y.n, y.sum, y.sum2, tt == per_pair_tpb.end() ? 0.0 : tt->second})
          sums.push_back(v);
      }
    group.sum_in_place(sums);
    group.sum_in_place(counts);
    std::size_t q = 0;
    for (double* v : {&area, &volume, &elec_v, &ion_v, &tpb, &tpb_active, &bond_a.n, &bond_a.sum, &bond_a.sum2,
                      &bond_ar.n, &bond_ar.sum, &bond_ar.sum2})
      *v = sums[q++];
    rep.pair_contacts = counts[0];
    rep.plane_contacts = counts[1];
    per_pair.clear();  // rebuilt from the summed entries
    per_pair_tpb.clear();
    for (int ma = 0; ma < nm; ++ma)
      for (int mb = ma; mb < nm; ++mb, q += 7) {
        if (sums[q] == 0) continue;
        auto& st = per_pair[{ma, mb}];
        st.first.n = sums[q];
        st.first.sum = sums[q + 1];
        st.first.sum2 = sums[q + 2];
        st.second.n = sums[q + 3];
        st.second.sum = sums[q + 4];
        st.second.sum2 = sums[q + 5];
        if (sums[q + 6] != 0) per_pair_tpb[{ma, mb}] = sums[q + 6];
      }
  }
  SINTER_VERIFY(volume > 0, InputError, "no particle centre lies in the measuring region; reduce analysis.lateral_margin");
  const double norm = (1.0 - rep.porosity) / volume;  // E9 normalization
  rep.pore_surface = norm * area;
  rep.pore_surface_bound = 6.0 * (1.0 - rep.porosity) / dia.sauter;
  rep.tpb_total = norm * tpb;
  rep.tpb_active = norm * tpb_active;
  rep.electronic_fraction = elec_v + ion_v > 0 ? elec_v / (elec_v + ion_v) : 0.0;

  long coord_sum = 0, coord_all = 0, coord_max = -1;
  for (std::size_t k = 0; k < n_own; ++k)
    if (in_region[k]) coord_max = std::max(coord_max, coord[k]);  // the same histogram length on every rank
  coord_max = long(over.max(double(coord_max)));
  rep.coordination_histogram.assign(std::size_t(coord_max + 1), 0);
  for (std::size_t k = std::size_t(own.begin); k < std::size_t(own.end); ++k) {
    if (skip[k]) continue;
    coord_all += coord[k];
    if (!in_region[k]) continue;
    coord_sum += coord[k];
    ++rep.coordination_histogram[std::size_t(coord[k])];
  }
  coord_all = group.sum(coord_all);
  coord_sum = group.sum(coord_sum);
  group.sum_in_place(rep.coordination_histogram);
  rep.mean_coordination = rep.particles_in_region ? double(coord_sum) / double(rep.particles_in_region) : 0.0;
  rep.mean_coordination_all = rep.particles ? double(coord_all) / double(rep.particles) : 0.0;
  rep.mean_bond_radius = bond_a.mean();
  rep.std_bond_radius = bond_a.std();
  rep.mean_a_over_r = bond_ar.mean();
  rep.std_a_over_r = bond_ar.std();
  for (const auto& [key, st] : per_pair) {
    MaterialPairStats m;
    m.a = key.first;
    m.b = key.second;
    m.contacts = long(st.first.n);
    m.mean_bond_radius = st.first.mean();
    m.std_bond_radius = st.first.std();
    m.mean_a_over_r = st.second.mean();
    const Phase pa = mats.items[std::size_t(m.a)].phase, pb = mats.items[std::size_t(m.b)].phase;
    m.electronic_ionic = (pa == Phase::Electronic && pb == Phase::Ionic) || (pa == Phase::Ionic && pb == Phase::Electronic);
    m.tpb_density = m.electronic_ionic ? norm * per_pair_tpb[key] : kNaN;
    rep.pairs.push_back(m);
  }

  // E11 beside the measured TPB.
  if (green) {
    rep.e11_coordination = e11_coordination_form(rep.porosity, green->porosity, rep.mean_coordination,
                                                 rep.electronic_fraction, 0.5 * dia.mean);
    rep.e11_thickness = e11_thickness_form(rep.porosity, 1.0 - rep.shrink_z, rep.electronic_fraction, dia.mean);
  } else {
    rep.e11_coordination = rep.e11_thickness = kNaN;
  }
  return rep;
}

}  // namespace sinter
