#include "analysis/percolation.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "parallel/share_clusters.hpp"

namespace sinter {

namespace {

int root(std::vector<int>& parent, int a) {
  while (parent[std::size_t(a)] != a) {
    parent[std::size_t(a)] = parent[std::size_t(parent[std::size_t(a)])];
    a = parent[std::size_t(a)];
  }
  return a;
}

}  // namespace

PhaseClusters find_clusters(std::size_t n, const std::vector<Phase>& phase_of, const std::vector<Bond>& bonds,
                            const BoundaryContact& touch, const std::vector<bool>& skip) {
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  std::vector<char> bottom(touch.bottom), top(touch.top);
  bottom.resize(n, 0);
  top.resize(n, 0);
  for (const Bond& b : bonds) {
    if (b.kind == ContactKind::Bottom) bottom[std::size_t(b.i)] = 1;
    if (b.kind == ContactKind::Top) top[std::size_t(b.i)] = 1;
    if (b.kind != ContactKind::Pair || phase_of[std::size_t(b.i)] != phase_of[std::size_t(b.j)]) continue;
    const int ri = root(parent, b.i), rj = root(parent, b.j);
    if (ri != rj) parent[std::size_t(std::max(ri, rj))] = std::min(ri, rj);
  }
  PhaseClusters pc;
  pc.cluster.assign(n, -1);
  std::vector<int> id_of_root(n, -1);
  for (std::size_t k = 0; k < n; ++k) {
    if (!skip.empty() && skip[k]) continue;
    const int r = root(parent, int(k));
    if (id_of_root[std::size_t(r)] < 0) {
      id_of_root[std::size_t(r)] = pc.count++;
      pc.reaches_bottom.push_back(0);
      pc.reaches_top.push_back(0);
    }
    const int c = id_of_root[std::size_t(r)];
    pc.cluster[k] = c;
    if (bottom[k]) pc.reaches_bottom[std::size_t(c)] = 1;
    if (top[k]) pc.reaches_top[std::size_t(c)] = 1;
  }
  return pc;
}

PhaseClusters find_clusters(const Sample& s, const std::vector<Phase>& phase_of, const std::vector<Bond>& bonds,
                            const BoundaryContact& touch, const std::vector<bool>& skip, const ProcessGroup& group) {
  const Share& sh = s.share;
  const int n = int(s.p.size()), n_own = sh.n_owned;
  std::vector<char> bottom(touch.bottom), top(touch.top);
  bottom.resize(std::size_t(n), 0);
  top.resize(std::size_t(n), 0);
  UnionFind uf(n);
  for (const Bond& b : bonds) {
    if (b.kind == ContactKind::Bottom) bottom[std::size_t(b.i)] = 1;
    if (b.kind == ContactKind::Top) top[std::size_t(b.i)] = 1;
    if (b.kind != ContactKind::Pair || phase_of[std::size_t(b.i)] != phase_of[std::size_t(b.j)]) continue;
    uf.unite(b.i, b.j);
  }
  const Owners own{group, sh.n_global + 1};
  const std::vector<long> lab = agree_labels(uf, s, {}, own, group);
  PhaseClusters pc;
  for (int a = 0; a < n; ++a)
    if (skip.empty() || !skip[std::size_t(a)]) pc.label.push_back(lab[std::size_t(a)]);
  std::sort(pc.label.begin(), pc.label.end());
  pc.label.erase(std::unique(pc.label.begin(), pc.label.end()), pc.label.end());
  pc.count = int(pc.label.size());
  pc.cluster.assign(std::size_t(n), -1);
  pc.phase.assign(pc.label.size(), Phase::Inert);
  // Each owned particle's count, volume and flags go to its cluster's total (summed by the label's owner).
  std::vector<std::array<double, 4>> v(pc.label.size(), {0.0, 0.0, 0.0, 0.0});
  for (int a = 0; a < n; ++a) {
    if (!skip.empty() && skip[std::size_t(a)]) continue;
    const int c = int(std::lower_bound(pc.label.begin(), pc.label.end(), lab[std::size_t(a)]) - pc.label.begin());
    pc.cluster[std::size_t(a)] = c;
    pc.phase[std::size_t(c)] = phase_of[std::size_t(a)];
    if (a >= n_own) continue;
    const double r = s.p.radius[std::size_t(a)];
    auto& e = v[std::size_t(c)];
    e[0] += 1.0;
    e[1] += 4.0 / 3.0 * M_PI * r * r * r;
    if (bottom[std::size_t(a)]) e[2] = 1.0;
    if (top[std::size_t(a)]) e[3] = 1.0;
  }
  const auto t = total_by_owner<4>(pc.label, v, own, group);
  for (const auto& e : t) {
    pc.size.push_back(long(e[0]));
    pc.volume.push_back(e[1]);
    pc.reaches_bottom.push_back(e[2] > 0.0);
    pc.reaches_top.push_back(e[3] > 0.0);
  }
  return pc;
}

PhasePercolation phase_percolation(Phase phase, const Sample& s, const PhaseClusters& pc, const ProcessGroup& group) {
  const Share& sh = s.share;
  PhasePercolation out;
  out.phase = phase;
  double particles = 0.0, clusters = 0.0, spanning = 0.0, span_v = 0.0, bottom_v = 0.0, top_v = 0.0;
  double largest = 0.0, largest_size = 0.0, largest_label = -1.0;
  for (std::size_t c = 0; c < pc.label.size(); ++c) {
    const long l = pc.label[c];
    if (pc.phase[c] != phase || l < sh.owned_begin || l >= sh.owned_begin + sh.n_owned || pc.size[c] == 0) continue;
    const double v = pc.volume[c];
    particles += double(pc.size[c]);
    out.volume += v;
    ++clusters;
    if (v > largest) {  // clusters in ascending label: the first of equal volumes, as in one process
      largest = v;
      largest_size = double(pc.size[c]);
      largest_label = double(l);
    }
    if (pc.reaches_bottom[c]) bottom_v += v;
    if (pc.reaches_top[c]) top_v += v;
    if (pc.reaches_bottom[c] && pc.reaches_top[c]) {
      span_v += v;
      ++spanning;
    }
  }
  std::vector<double> sums{particles, out.volume, clusters, spanning, span_v, bottom_v, top_v};
  group.sum_in_place(sums);
  out.particles = long(sums[0]);
  out.volume = sums[1];
  out.clusters = long(sums[2]);
  out.spanning_clusters = long(sums[3]);
  // The largest cluster: the largest volume over the ranks, the lowest label among equal ones.
  const std::vector<double> best = group.all_of(std::vector<double>{largest, largest_size, largest_label});
  largest = 0.0;
  double best_label = -1.0;
  for (std::size_t q = 0; q + 2 < best.size(); q += 3)
    if (best[q + 2] >= 0 && (best[q] > largest || (best[q] == largest && best[q + 2] < best_label))) {
      largest = best[q];
      out.largest_cluster = long(best[q + 1]);
      best_label = best[q + 2];
    }
  if (out.volume > 0) {
    out.largest_fraction = largest / out.volume;
    out.spanning_fraction = sums[4] / out.volume;
    out.bottom_fraction = sums[5] / out.volume;
    out.top_fraction = sums[6] / out.volume;
  }
  return out;
}

PhasePercolation phase_percolation(Phase phase, const std::vector<Phase>& phase_of, const std::vector<double>& radius,
                                   const PhaseClusters& pc, const std::vector<bool>& skip) {
  PhasePercolation out;
  out.phase = phase;
  std::vector<double> vol(std::size_t(pc.count), 0.0);
  std::vector<long> cnt(std::size_t(pc.count), 0);
  for (std::size_t k = 0; k < phase_of.size(); ++k) {
    if ((!skip.empty() && skip[k]) || phase_of[k] != phase) continue;
    const double v = 4.0 / 3.0 * M_PI * radius[k] * radius[k] * radius[k];
    const std::size_t c = std::size_t(pc.cluster[k]);
    vol[c] += v;
    ++cnt[c];
    ++out.particles;
    out.volume += v;
  }
  double largest = 0.0;
  for (std::size_t c = 0; c < vol.size(); ++c) {
    if (cnt[c] == 0) continue;
    ++out.clusters;
    if (vol[c] > largest) {
      largest = vol[c];
      out.largest_cluster = cnt[c];
    }
    if (pc.reaches_bottom[c]) out.bottom_fraction += vol[c];
    if (pc.reaches_top[c]) out.top_fraction += vol[c];
    if (pc.reaches_bottom[c] && pc.reaches_top[c]) {
      out.spanning_fraction += vol[c];
      ++out.spanning_clusters;
    }
  }
  if (out.volume > 0) {
    out.largest_fraction = largest / out.volume;
    out.spanning_fraction /= out.volume;
    out.bottom_fraction /= out.volume;
    out.top_fraction /= out.volume;
  }
  return out;
}

}  // namespace sinter
