#include "analysis/percolation.hpp"

#include <cmath>
#include <numeric>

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
