#include "analysis/microstructure.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "core/domain.hpp"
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
  const Domain dom(s, group);
  const ProcessGroup& over = dom.group();
  const std::size_t own = std::size_t(dom.n_owned());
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
  const Domain dom(s, group);
  double s1 = 0, s2 = 0, s3 = 0;
  long n = 0;
  std::map<int, std::pair<double, long>> per_species;
  for (std::size_t k = 0; k < std::size_t(dom.n_owned()); ++k) {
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
  {  // the sums of every rank (of a share), per species on the dense range of species
    int species = 0;
    for (const auto& [sp, e] : per_species) species = std::max(species, sp + 1);
    species = int(dom.max(double(species)));
    std::vector<double> sums{s1, s2, s3, double(n)};
    for (int sp = 0; sp < species; ++sp) {
      const auto it = per_species.find(sp);
      sums.push_back(it == per_species.end() ? 0.0 : it->second.first);
      sums.push_back(it == per_species.end() ? 0.0 : double(it->second.second));
    }
    dom.sum_in_place(sums);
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

double e8_porosity(double eps_i, double delta_v, double phi_nio) { return eps_i + delta_v * (1.0 - eps_i) * phi_nio; }

double e11_coordination_form(double eps, double eps0, double z, double phi, double r) {
  const double ratio = std::cbrt((1.0 - eps0) / (1.0 - eps));
  return 3.0 * (1.0 - eps) * z * phi * (1.0 - phi) / (r * r) * std::sqrt(std::max(0.0, 1.0 - ratio));
}

double e11_thickness_form(double eps, double thickness_ratio, double phi, double d) {
  return 72.0 * (1.0 - eps) / (d * d) * phi * (1.0 - phi) * std::sqrt(std::max(0.0, 1.0 - thickness_ratio));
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

namespace {

/// What every part of one analysis shares: the state, how the work is split over the ranks, the
/// analysed particles and their diameters. Of a whole sample (every rank holds it) the particle and
/// bond sums are split by the owner of the particle (of a bond's first particle) and the clusters
/// are found on every rank; of a share (Sample::share) each rank sums over its own particles and
/// the contacts it counts (counts_here), and the clusters are joined across ranks.
struct Analysed {
  const Sample& s;
  const MaterialTable& mats;
  const ProcessGroup& group;
  Domain dom;             ///< whole-sample counts: this rank's own particles, summed over a share's ranks
  Domain split;           ///< the particle and bond sums, split over the ranks (of a whole sample too)
  std::vector<bool> skip; ///< pore formers (not analysed)
  Diameters dia;          ///< m
};

/// The sample's size, and its shrinkage against the green reference (NaN without one).
Size measure_size(const Analysed& c, const GreenReference* green, MicrostructureReport& rep) {
  const Size sz = sample_size(c.s, c.skip, c.group);
  rep.height = sz.height;
  rep.extent_x = sz.ex;
  rep.extent_y = sz.ey;
  if (green) {
    rep.green = *green;
    const double h0 = c.s.box.top == TopMode::Plate ? green->height : green->column_height;
    rep.shrink_z = 1.0 - sz.height / h0;
    rep.shrink_x = 1.0 - sz.ex / green->extent_x;
    rep.shrink_y = 1.0 - sz.ey / green->extent_y;
  } else {
    rep.shrink_z = rep.shrink_x = rep.shrink_y = kNaN;
  }
  return sz;
}

/// Porosity of the measuring region on one grid that also tiles the z-profile slabs exactly, its
/// grid error, the profile, and each layer's porosity of a stacked sample.
void measure_porosity(const Analysed& c, const AnalysisSettings& set, MicrostructureReport& rep) {
  const Sample& s = c.s;
  const double margin = set.lateral_margin * 2.0 * s.max_radius();
  rep.region = measuring_region(s, margin, margin, c.group);
  const Region& reg = rep.region;
  const Vec3 ext = reg.hi - reg.lo;
  rep.voxel = c.dia.mean / set.voxels_per_diameter;
  const double slab = set.slab_thickness > 0 ? set.slab_thickness : c.dia.small;
  const int nslabs = std::max(1, int(std::lround(ext.z() / slab)));
  const int per_slab = std::max(1, int(std::ceil(ext.z() / nslabs / rep.voxel)));
  const int nx = std::max(1, int(std::ceil(ext.x() / rep.voxel))), ny = std::max(1, int(std::ceil(ext.y() / rep.voxel)));
  const int nz = nslabs * per_slab;
  const double dz = ext.z() / nz;
  PorosityMeter meter;
  meter.set_group(c.group);
  const std::vector<std::size_t> layer_solid = meter.solid_per_layer(s, reg, nx, ny, nz, c.skip);
  const double per_layer_voxels = double(nx) * ny;
  std::size_t filled = 0;
  for (std::size_t v : layer_solid) filled += v;
  rep.porosity = 1.0 - double(filled) / (per_layer_voxels * nz);
  {
    const int cx = std::max(1, (nx + 1) / 2), cy = std::max(1, (ny + 1) / 2), cz = std::max(1, (nz + 1) / 2);
    std::size_t cf = 0;
    for (std::size_t v : meter.solid_per_layer(s, reg, cx, cy, cz, c.skip)) cf += v;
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
  for (std::size_t k = 0; k < std::size_t(c.dom.n_owned()); ++k)
    if (!c.skip[k]) n_layers = std::max(n_layers, s.p.layer[k] + 1);
  n_layers = int(c.dom.max(double(n_layers)));
  if (n_layers <= 1) return;
  const LayeredPorosity lp = layered_porosity(s, reg, rep.voxel, n_layers, margin, meter, c.skip);
  const std::vector<double>& bounds = lp.z_bounds;
  for (int l = 0; l < n_layers; ++l) {
    LayerPorosity lay;
    lay.layer = l;
    lay.z_lo = bounds[std::size_t(l)];
    lay.z_hi = bounds[std::size_t(l) + 1];
    lay.porosity = lp.layer[std::size_t(l)];
    for (std::size_t k = 0; k < std::size_t(c.dom.n_owned()); ++k) lay.particles += !c.skip[k] && s.p.layer[k] == l;
    lay.particles = c.dom.sum(lay.particles);
    rep.layers.push_back(lay);
  }
  for (auto& sl : rep.profile) {
    const double mid = 0.5 * (sl.z_lo + sl.z_hi);
    for (std::size_t l = 0; l + 1 < bounds.size(); ++l)
      if (mid >= bounds[l]) sl.layer = int(l);
  }
}

/// The bonds, which particles lie in the measuring region, and each particle's phase.
struct BondsAndPhases {
  std::vector<Bond> bonds;
  std::vector<char> in_region;
  std::vector<Phase> phase_of;
};

BondsAndPhases bonds_and_phases(const Analysed& c, const ContactNetwork& net, MicrostructureReport& rep) {
  const Sample& s = c.s;
  const Region& reg = rep.region;
  const std::size_t n = s.p.size();
  BondsAndPhases b{analysis_bonds(s, net, c.skip), std::vector<char>(n, 0), std::vector<Phase>(n)};
  for (std::size_t k = 0; k < n; ++k) {
    b.in_region[k] = !c.skip[k] && (s.box.periodic_xy ? s.p.x[k].z() >= reg.lo.z() && s.p.x[k].z() < reg.hi.z()
                                                       : reg.contains(s.p.x[k]));
    if (k < std::size_t(c.dom.n_owned())) rep.particles_in_region += b.in_region[k];
    b.phase_of[k] = c.mats.items[std::size_t(s.p.material[k])].phase;
  }
  rep.particles_in_region = c.dom.sum(rep.particles_in_region);
  return b;
}

/// Percolation: clusters per phase, boundary contact by distance (and by plane bonds). height: the
/// sample's (measure_size).
PhaseClusters percolation(const Analysed& c, const AnalysisSettings& set, double height, const BondsAndPhases& bp,
                          MicrostructureReport& rep) {
  const Sample& s = c.s;
  const std::size_t n = s.p.size();
  BoundaryContact touch;
  touch.bottom.assign(n, 0);
  touch.top.assign(n, 0);
  const double near = set.plane_distance * c.dia.mean;
  const double top_depth = s.box.top == TopMode::Plate ? near : set.free_top_depth * c.dia.mean;
  // A free bottom (reduction: no substrate) is treated like a free top: its mean column surface.
  const double bottom_z = s.box.bottom_free ? column_bottom_height(s, c.skip, 2.0 * s.mean_radius(), c.group) : 0.0;
  const double bottom_depth = s.box.bottom_free ? set.free_top_depth * c.dia.mean : near;
  const double top_z = bottom_z + height;
  for (std::size_t k = 0; k < n; ++k) {
    if (c.skip[k]) continue;
    touch.bottom[k] = s.p.x[k].z() - s.p.radius[k] <= bottom_z + bottom_depth;
    touch.top[k] = s.p.x[k].z() + s.p.radius[k] >= top_z - top_depth;
  }
  const PhaseClusters pc = c.dom.distributed() ? find_clusters(s, bp.phase_of, bp.bonds, touch, c.skip, c.group)
                                   : find_clusters(n, bp.phase_of, bp.bonds, touch, c.skip);
  for (Phase ph : {Phase::Electronic, Phase::Ionic, Phase::Inert}) {
    const PhasePercolation pp = c.dom.distributed() ? phase_percolation(ph, s, pc, c.group)
                                        : phase_percolation(ph, bp.phase_of, s.p.radius, pc, c.skip);
    if (pp.particles > 0) rep.percolation.push_back(pp);
  }
  return pc;
}

/// The sums over particles and bonds behind the surface (E9), the TPB and the contact statistics.
struct ContactSums {
  double area = 0.0, volume = 0.0, elec_v = 0.0, ion_v = 0.0;  ///< m², m³
  double tpb = 0.0, tpb_active = 0.0;                           ///< m
  Stats bond_a, bond_ar;                                        ///< a (m), a/R
  std::map<std::pair<int, int>, std::pair<Stats, Stats>> per_pair;  ///< per material pair: (a, a/R)
  std::map<std::pair<int, int>, double> per_pair_tpb;               ///< m
  std::vector<long> coord;  ///< pair contacts per particle (every rank counts every particle's)
};

/// This rank's part of the sums; the contacts counted into rep.pair_contacts and plane_contacts.
ContactSums sum_contacts(const Analysed& c, const BondsAndPhases& bp, const PhaseClusters& pc,
                         MicrostructureReport& rep) {
  const Sample& s = c.s;
  const Region& reg = rep.region;
  const std::vector<char>& in_region = bp.in_region;
  const std::vector<Phase>& phase_of = bp.phase_of;
  auto is_ei = [&](int i, int j) {
    const Phase a = phase_of[std::size_t(i)], b = phase_of[std::size_t(j)];
    return (a == Phase::Electronic && b == Phase::Ionic) || (a == Phase::Ionic && b == Phase::Electronic);
  };
  // The rank where a bond's sums count: the owner of its first particle (whole sample), or of its
  // particle with the lowest global node (share; a plane bond's particle).
  auto counted = [&](const Bond& b) { return b.kind == ContactKind::Pair ? c.split.counts(b.i, b.j) : c.split.counts(b.i); };
  ContactSums t;
  for (std::size_t k = std::size_t(c.split.owned().begin); k < std::size_t(c.split.owned().end); ++k) {
    if (!in_region[k]) continue;
    const double r = s.p.radius[k];
    t.area += 4.0 * M_PI * r * r;
    t.volume += sphere_volume(r);
    if (phase_of[k] == Phase::Electronic) t.elec_v += sphere_volume(r);
    if (phase_of[k] == Phase::Ionic) t.ion_v += sphere_volume(r);
  }
  t.coord.assign(s.p.size(), 0);
  for (const Bond& b : bp.bonds) {
    const std::size_t i = std::size_t(b.i);
    const double ri = s.p.radius[i];
    if (b.kind == ContactKind::Pair) {  // every rank counts every particle's contacts
      ++t.coord[i];
      ++t.coord[std::size_t(b.j)];
    }
    if (!counted(b)) continue;
    if (b.kind != ContactKind::Pair) {
      const double dist = b.kind == ContactKind::Bottom ? s.p.x[i].z() : s.box.top_z - s.p.x[i].z();
      if (!in_region[i]) continue;
      ++rep.plane_contacts;
      t.area -= cap_area(ri, b.a);
      t.area += 2.0 * M_PI * b.a * std::max(0.0, dist - std::sqrt(std::max(0.0, ri * ri - b.a * b.a)));
      continue;
    }
    const std::size_t j = std::size_t(b.j);
    const double rj = s.p.radius[j];
    if (in_region[i]) t.area -= cap_area(ri, b.a);
    if (in_region[j]) t.area -= cap_area(rj, b.a);
    const Vec3 d = separation(s, b.i, b.j);
    const double dn = d.norm();
    const double xi = dn > 0 ? (dn * dn + ri * ri - rj * rj) / (2.0 * dn) : 0.0;
    // A periodic sample's region is the whole box in x and y: only z can put a contact outside.
    const Vec3 point = s.p.x[i] + (dn > 0 ? Vec3(d * (xi / dn)) : Vec3(Vec3::Zero()));
    if (s.box.periodic_xy ? (point.z() < reg.lo.z() || point.z() >= reg.hi.z()) : !reg.contains(point)) continue;
    ++rep.pair_contacts;
    t.area += 2.0 * M_PI * b.a * neck_length(ri, rj, dn, b.a);
    const double ar = b.a / std::min(ri, rj);
    t.bond_a.add(b.a);
    t.bond_ar.add(ar);
    const int ma = std::min(s.p.material[i], s.p.material[j]), mb = std::max(s.p.material[i], s.p.material[j]);
    auto& st = t.per_pair[{ma, mb}];
    st.first.add(b.a);
    st.second.add(ar);
    if (is_ei(b.i, b.j)) {
      const double len = 2.0 * M_PI * b.a;
      t.tpb += len;
      t.per_pair_tpb[{ma, mb}] += len;
      const std::size_t e = phase_of[i] == Phase::Electronic ? i : j, io = e == i ? j : i;
      if (pc.reaches_top[std::size_t(pc.cluster[e])] && pc.reaches_bottom[std::size_t(pc.cluster[io])])
        t.tpb_active += 2.0 * M_PI * b.a;
    }
  }
  return t;
}

/// Sums every rank's part of t and of rep's contact counts (collective; nm: materials). Per
/// material pair on the dense grid of pairs, so that every rank sums the same entries.
void sum_over_ranks(ContactSums& t, int nm, const ProcessGroup& group, MicrostructureReport& rep) {
  std::vector<double> sums{t.area, t.volume, t.elec_v, t.ion_v, t.tpb, t.tpb_active, t.bond_a.n, t.bond_a.sum,
                           t.bond_a.sum2, t.bond_ar.n, t.bond_ar.sum, t.bond_ar.sum2};
  std::vector<long> counts{rep.pair_contacts, rep.plane_contacts};
  for (int ma = 0; ma < nm; ++ma)
    for (int mb = ma; mb < nm; ++mb) {
      const auto it = t.per_pair.find({ma, mb});
      const Stats none;
      const Stats& x = it == t.per_pair.end() ? none : it->second.first;
      const Stats& y = it == t.per_pair.end() ? none : it->second.second;
      const auto tt = t.per_pair_tpb.find({ma, mb});
      for (double v : {x.n, x.sum, x.sum2, y.n, y.sum, y.sum2, tt == t.per_pair_tpb.end() ? 0.0 : tt->second})
        sums.push_back(v);
    }
  group.sum_in_place(sums);
  group.sum_in_place(counts);
  std::size_t q = 0;
  for (double* v : {&t.area, &t.volume, &t.elec_v, &t.ion_v, &t.tpb, &t.tpb_active, &t.bond_a.n, &t.bond_a.sum,
                    &t.bond_a.sum2, &t.bond_ar.n, &t.bond_ar.sum, &t.bond_ar.sum2})
    *v = sums[q++];
  rep.pair_contacts = counts[0];
  rep.plane_contacts = counts[1];
  t.per_pair.clear();  // rebuilt from the summed entries
  t.per_pair_tpb.clear();
  for (int ma = 0; ma < nm; ++ma)
    for (int mb = ma; mb < nm; ++mb, q += 7) {
      if (sums[q] == 0) continue;
      auto& st = t.per_pair[{ma, mb}];
      st.first.n = sums[q];
      st.first.sum = sums[q + 1];
      st.first.sum2 = sums[q + 2];
      st.second.n = sums[q + 3];
      st.second.sum = sums[q + 4];
      st.second.sum2 = sums[q + 5];
      if (sums[q + 6] != 0) t.per_pair_tpb[{ma, mb}] = sums[q + 6];
    }
}

/// Coordination (histogram, means over the region and over all particles), bond radii and the
/// statistics per material pair. norm: the E9 normalization, 1/m³.
void contact_statistics(const Analysed& c, const BondsAndPhases& bp, ContactSums& t, double norm,
                        MicrostructureReport& rep) {
  const std::vector<long>& coord = t.coord;
  long coord_sum = 0, coord_all = 0, coord_max = -1;
  for (std::size_t k = 0; k < std::size_t(c.dom.n_owned()); ++k)
    if (bp.in_region[k]) coord_max = std::max(coord_max, coord[k]);  // the same histogram length on every rank
  coord_max = long(c.dom.max(double(coord_max)));
  rep.coordination_histogram.assign(std::size_t(coord_max + 1), 0);
  for (std::size_t k = std::size_t(c.split.owned().begin); k < std::size_t(c.split.owned().end); ++k) {
    if (c.skip[k]) continue;
    coord_all += coord[k];
    if (!bp.in_region[k]) continue;
    coord_sum += coord[k];
    ++rep.coordination_histogram[std::size_t(coord[k])];
  }
  coord_all = c.split.sum(coord_all);
  coord_sum = c.split.sum(coord_sum);
  c.split.sum_in_place(rep.coordination_histogram);
  rep.mean_coordination = rep.particles_in_region ? double(coord_sum) / double(rep.particles_in_region) : 0.0;
  rep.mean_coordination_all = rep.particles ? double(coord_all) / double(rep.particles) : 0.0;
  rep.mean_bond_radius = t.bond_a.mean();
  rep.std_bond_radius = t.bond_a.std();
  rep.mean_a_over_r = t.bond_ar.mean();
  rep.std_a_over_r = t.bond_ar.std();
  for (const auto& [key, st] : t.per_pair) {
    MaterialPairStats m;
    m.a = key.first;
    m.b = key.second;
    m.contacts = long(st.first.n);
    m.mean_bond_radius = st.first.mean();
    m.std_bond_radius = st.first.std();
    m.mean_a_over_r = st.second.mean();
    const Phase pa = c.mats.items[std::size_t(m.a)].phase, pb = c.mats.items[std::size_t(m.b)].phase;
    m.electronic_ionic = (pa == Phase::Electronic && pb == Phase::Ionic) || (pa == Phase::Ionic && pb == Phase::Electronic);
    m.tpb_density = m.electronic_ionic ? norm * t.per_pair_tpb[key] : kNaN;
    rep.pairs.push_back(m);
  }
}

}  // namespace

MicrostructureReport analyze_microstructure(const Sample& s, const ContactNetwork& net, const MaterialTable& mats,
                                            const AnalysisSettings& set, const GreenReference* green,
                                            const ProcessGroup& group) {
  MicrostructureReport rep;
  const std::vector<bool> skip = fugitive_mask(s, mats);
  const Analysed c{s, mats, group, Domain(s, group), Domain::split(s, group), skip, diameters(s, skip, group)};
  rep.mean_diameter = c.dia.mean;
  rep.sauter_diameter = c.dia.sauter;
  rep.small_diameter = c.dia.small;
  for (std::size_t k = 0; k < std::size_t(c.dom.n_owned()); ++k) rep.particles += !skip[k];
  rep.particles = c.dom.sum(rep.particles);

  const Size sz = measure_size(c, green, rep);
  measure_porosity(c, set, rep);
  const BondsAndPhases bp = bonds_and_phases(c, net, rep);
  const PhaseClusters pc = percolation(c, set, sz.height, bp, rep);

  // Surface (E9), TPB, contact statistics.
  ContactSums t = sum_contacts(c, bp, pc, rep);
  sum_over_ranks(t, int(mats.size()), c.split.group(), rep);
  SINTER_VERIFY(t.volume > 0, InputError, "no particle centre lies in the measuring region; reduce analysis.lateral_margin");
  const double norm = (1.0 - rep.porosity) / t.volume;  // E9 normalization
  rep.pore_surface = norm * t.area;
  rep.pore_surface_bound = 6.0 * (1.0 - rep.porosity) / c.dia.sauter;
  rep.tpb_total = norm * t.tpb;
  rep.tpb_active = norm * t.tpb_active;
  rep.electronic_fraction = t.elec_v + t.ion_v > 0 ? t.elec_v / (t.elec_v + t.ion_v) : 0.0;
  contact_statistics(c, bp, t, norm, rep);

  // E11 beside the measured TPB.
  if (green) {
    rep.e11_coordination = e11_coordination_form(rep.porosity, green->porosity, rep.mean_coordination,
                                                 rep.electronic_fraction, 0.5 * c.dia.mean);
    rep.e11_thickness = e11_thickness_form(rep.porosity, 1.0 - rep.shrink_z, rep.electronic_fraction, c.dia.mean);
  } else {
    rep.e11_coordination = rep.e11_thickness = kNaN;
  }
  return rep;
}

}  // namespace sinter
