#include "analysis/layer_geometry.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "core/domain.hpp"
#include "parallel/partition.hpp"

namespace sinter {

namespace {
/// A column's extreme surface height as it travels to the rank that merges the column.
struct ColumnRecord {
  long kx, ky;
  double z;
};

/// Mean over lateral columns of the highest (top) or lowest particle surface in each column, over
/// the domain's own particles. For a distributed share each column's extremes go to one rank (by
/// the column's key), which merges them; the means of the ranks' columns are then summed.
double column_surface(const Sample& s, const std::vector<bool>& skip, double column, bool top, const Domain& dom) {
  std::map<std::pair<long, long>, double> ext;
  auto merge = [&](const std::pair<long, long>& key, double z) {
    auto it = ext.find(key);
    if (it == ext.end()) ext.emplace(key, z);
    else it->second = top ? std::max(it->second, z) : std::min(it->second, z);
  };
  for (std::size_t k = 0; k < std::size_t(dom.n_owned()); ++k) {
    if (!skip.empty() && skip[k]) continue;
    merge({long(std::floor(s.p.x[k].x() / column)), long(std::floor(s.p.x[k].y() / column))},
          top ? s.p.x[k].z() + s.p.radius[k] : s.p.x[k].z() - s.p.radius[k]);
  }
  if (dom.distributed()) {  // a column may span ranks: its owner by key merges it
    const int P = dom.group().size();
    std::vector<std::vector<char>> send(static_cast<std::size_t>(P));
    for (const auto& [key, z] : ext) {
      const unsigned long h = (unsigned long)(key.first) * 73856093UL ^ (unsigned long)(key.second) * 19349663UL;
      put_bytes(send[std::size_t(h % unsigned(P))], ColumnRecord{key.first, key.second, z});
    }
    const std::vector<char> got = dom.group().exchange(send);
    ext.clear();
    for (std::size_t at = 0; at < got.size();) {
      const auto c = get_bytes<ColumnRecord>(got, at);
      merge({c.kx, c.ky}, c.z);
    }
  }
  double sum = 0.0;
  for (const auto& [key, z] : ext) sum += z;
  const double columns = dom.sum(double(ext.size()));
  return columns > 0 ? dom.sum(sum) / columns : 0.0;
}
}  // namespace

double column_top_height(const Sample& s, const std::vector<bool>& skip, double column, const ProcessGroup& group) {
  return column_surface(s, skip, column, true, Domain(s, group));
}

double column_bottom_height(const Sample& s, const std::vector<bool>& skip, double column, const ProcessGroup& group) {
  return column_surface(s, skip, column, false, Domain(s, group));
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
  const Domain dom(s, group);
  std::vector<std::pair<double, int>> zl;
  for (std::size_t k = 0; k < std::size_t(dom.n_owned()); ++k)
    if (!skip[k]) zl.emplace_back(s.p.x[k].z(), s.p.layer[k]);
  if (!dom.distributed()) return interfaces_of(zl);  // all centres here: the serial scan
  int nl = 0;
  for (const auto& [z, layer] : zl) nl = std::max(nl, layer + 1);
  nl = int(dom.max(double(nl)));
  std::vector<double> out;
  for (int l = 0; l + 1 < nl; ++l) out.push_back(share_interface(zl, l, dom.group()));
  return out;
}

LayeredPorosity layered_porosity(const Sample& s, const Region& reg, double voxel, int n_layers, double margin,
                                 PorosityMeter& meter, const std::vector<bool>& skip_in) {
  const std::vector<bool> skip = skip_in.empty() ? std::vector<bool>(s.p.size(), false) : skip_in;
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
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
      const Domain dom(s, meter.group());
      const std::size_t own = std::size_t(dom.n_owned());
      const Region b = whole_bounds(
          surface_bounds(s, [&](std::size_t k) { return k < own && !skip[k] && s.p.layer[k] == l; }), dom.group());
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

}  // namespace sinter
