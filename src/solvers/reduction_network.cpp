// The reducer's bond network: loose particles, clusters and pins, the ghosts of a share, and the
// network and counts the analysis reads (the Newton solve is in reduction.cpp).
#include <algorithm>
#include <array>
#include <map>

#include "core/union_find.hpp"
#include "parallel/share_clusters.hpp"
#include "solvers/reduction.hpp"

namespace sinter {

namespace {
/// The bonded clusters (core/union_find.hpp).
using Clusters = UnionFind;

/// Unites the particles of every intact bond and counts each particle's intact bonds.
template <class Bonds>
void unite_intact(const Bonds& bonds, Clusters& cl, std::vector<int>& degree) {
  for (const auto& b : bonds)
    if (!b.broken) {
      cl.unite(b.i, b.j);
      ++degree[std::size_t(b.i)];
      ++degree[std::size_t(b.j)];
    }
}
}  // namespace

void Reducer::refresh_ghosts_if_moved() {
  if (!share_) return;
  const int own = s_.share.n_owned;
  double moved = 0.0;
  for (int a = 0; a < own; ++a) moved = std::max(moved, (s_.p.x[std::size_t(a)] - x_fetched_[std::size_t(a)]).norm());
  if (group_.max(moved) <= 0.5 * s_.max_radius()) return;
  // The bonds' and contacts' ends as global nodes (their orientation matters), kept through the fetch.
  const Share& sh = s_.share;
  int n = int(s_.p.size());
  std::vector<std::array<int, 2>> ends;
  ContactNetwork net;  // every bond and contact, whose other ends the fetch keeps as ghosts
  for (const Bond& b : bonds_) ends.push_back({sh.global_node(b.i, n), sh.global_node(b.j, n)});
  for (const Contact& k : contacts_) ends.push_back({sh.global_node(k.i, n), sh.global_node(k.j, n)});
  for (const Bond& b : bonds_) net.add(ContactKind::Pair, b.i, b.j, 0.0, 0.0);
  for (const Contact& k : contacts_) net.add(ContactKind::Pair, k.i, k.j, 0.0, 0.0);
  // Per-particle state that travels with the ghosts: the radius before reduction, the predictor.
  Eigen::VectorXd r0(3 * (n + 1)), dx;
  r0.setZero();
  for (int a = 0; a < n; ++a) r0[3 * a] = r0_[std::size_t(a)];
  if (!last_dx_.empty()) {
    dx.resize(3 * (n + 1));
    dx.tail(3).setZero();
    for (int a = 0; a < n; ++a) dx.segment<3>(3 * a) = last_dx_[std::size_t(a)];
  }
  refresh_ghosts(s_, net, group_, ghost_halo(s_), {&r0, &dx});
  n = int(s_.p.size());
  r0_.resize(std::size_t(n));
  reducing_.resize(std::size_t(n));
  for (int a = 0; a < n; ++a) {
    r0_[std::size_t(a)] = r0[3 * a];
    reducing_[std::size_t(a)] = s_.p.material[std::size_t(a)] == set_.material;
  }
  if (!last_dx_.empty()) {
    last_dx_.resize(std::size_t(n));
    for (int a = 0; a < n; ++a) last_dx_[std::size_t(a)] = dx.segment<3>(3 * a);
  }
  id_ = s_.p.id;
  std::size_t e = 0;
  for (Bond& b : bonds_) {
    b.i = sh.local_of(ends[e][0], n);
    b.j = sh.local_of(ends[e++][1], n);
  }
  for (Contact& k : contacts_) {
    k.i = sh.local_of(ends[e][0], n);
    k.j = sh.local_of(ends[e++][1], n);
  }
  active_.clear();
  for (const Bond& b : bonds_) active_.add(ContactKind::Pair, b.i, b.j, 0.0, 0.0);
  for (const Contact& k : contacts_) active_.add(ContactKind::Pair, k.i, k.j, 0.0, 0.0);
  asm_.invalidate();
  update_pins();
  x_fetched_.assign(s_.p.x.begin(), s_.p.x.begin() + own);
  ++ghost_refreshes_;
}

void Reducer::update_pins() {
  if (share_) return update_pins_share();
  const int n = int(s_.p.size());
  Clusters cl(n);
  std::vector<int> degree(std::size_t(n), 0);
  unite_intact(bonds_, cl, degree);
  loose_.assign(std::size_t(n), 0);
  std::vector<int> size(std::size_t(n), 0), anchor(std::size_t(n), -1);
  for (int k = 0; k < n; ++k) {
    if (degree[std::size_t(k)] == 0) {
      loose_[std::size_t(k)] = 1;
      continue;
    }
    const int root = cl.find(k);
    ++size[std::size_t(root)];
    int& a = anchor[std::size_t(root)];
    if (a < 0 || id_[std::size_t(k)] < id_[std::size_t(a)]) a = k;  // lowest global id: stable across renumbering
  }
  pinned_.clear();
  long clusters = 0;
  largest_ = 0;
  for (int k = 0; k < n; ++k) {
    if (loose_[std::size_t(k)] || anchor[std::size_t(cl.find(k))] == k)
      for (int c = 0; c < 3; ++c) pinned_.push_back(3 * k + c);
    if (size[std::size_t(k)] > 0) {
      ++clusters;
      largest_ = std::max<long>(largest_, size[std::size_t(k)]);
    }
  }
  for (int c = 0; c < 3; ++c) pinned_.push_back(3 * n + c);  // the (absent) plate node of the assembler
  detached_ = clusters > 0 ? clusters - 1 : 0;
  pinned_local_ = pinned_;
}

void Reducer::update_pins_share() {
  const Share& sh = s_.share;
  const int n = int(s_.p.size()), n_own = sh.n_owned, N = sh.n_global;
  Clusters cl(n);
  std::vector<int> degree(std::size_t(n), 0);
  unite_intact(bonds_, cl, degree);
  // Loose: no intact bond; an own particle's bonds are all here, a ghost's flag comes from its owner.
  const Owners by_node{group_, N + 1};
  loose_.assign(std::size_t(n), 0);
  std::vector<long> own_loose(static_cast<std::size_t>(n_own), 0L);
  for (int a = 0; a < n_own; ++a) own_loose[std::size_t(a)] = loose_[std::size_t(a)] = degree[std::size_t(a)] == 0;
  const std::vector<long> ghost_loose = ghost_values(s_, own_loose, by_node, group_);
  for (int a = n_own; a < n; ++a) loose_[std::size_t(a)] = ghost_loose[std::size_t(a - n_own)] != 0;
  // The bonded clusters, joined across the ranks, labelled by their lowest global id (the anchor, as
  // on one process).
  std::vector<long> key(id_.begin(), id_.end());
  const std::vector<long> label = agree_labels(cl, s_, {}, by_node, group_, &key);
  pinned_.clear();
  pinned_local_.clear();
  std::vector<long> anchors;  // the labels of the clusters anchored at an own particle
  for (int a = 0; a < n; ++a) {
    const bool anchor = !loose_[std::size_t(a)] && label[std::size_t(a)] == id_[std::size_t(a)];
    if (!loose_[std::size_t(a)] && !anchor) continue;
    const int g = sh.global_node(a, n);
    for (int c = 0; c < 3; ++c) {
      pinned_.push_back(3 * g + c);
      pinned_local_.push_back(3 * a + c);
    }
    if (anchor && a < n_own) anchors.push_back(label[std::size_t(a)]);
  }
  std::sort(anchors.begin(), anchors.end());
  // Cluster sizes: each rank's own particles per label, summed by the label's keeper (id mod P).
  std::map<long, double> mine;
  for (int a = 0; a < n_own; ++a)
    if (!loose_[std::size_t(a)]) mine[label[std::size_t(a)]] += 1.0;
  std::vector<long> labels;
  std::vector<std::array<double, 1>> counts;
  for (const auto& [l, c] : mine) {
    labels.push_back(l);
    counts.push_back({c});
  }
  const Owners by_id{group_, N + 1, true};
  const auto totals = total_by_owner<1>(labels, counts, by_id, group_);
  long clusters = 0, largest = 0;
  for (std::size_t k = 0; k < labels.size(); ++k)
    if (std::binary_search(anchors.begin(), anchors.end(), labels[k])) {
      ++clusters;
      largest = std::max(largest, long(totals[k][0]));
    }
  clusters = group_.sum(clusters);
  largest_ = long(group_.max(double(largest)));
  detached_ = clusters > 0 ? clusters - 1 : 0;
  for (int c = 0; c < 3; ++c) {
    pinned_.push_back(3 * N + c);  // the (absent) plate node of the assembler
    pinned_local_.push_back(3 * n + c);
  }
  std::sort(pinned_.begin(), pinned_.end());
  std::sort(pinned_local_.begin(), pinned_local_.end());
}

ContactNetwork Reducer::network() const {
  ContactNetwork out;
  const auto& x = s_.p.x;
  const auto& r = s_.p.radius;
  auto overlap = [&](int i, int j) { return r[std::size_t(i)] + r[std::size_t(j)] - (x[std::size_t(j)] - x[std::size_t(i)]).norm(); };
  auto r_star = [&](int i, int j) { return r[std::size_t(i)] * r[std::size_t(j)] / (r[std::size_t(i)] + r[std::size_t(j)]); };
  for (const Bond& b : bonds_) {
    if (!b.broken) {
      const double a = bond_radius(b);
      out.add(ContactKind::Pair, b.i, b.j, a * a, overlap(b.i, b.j));
      continue;
    }
    const double h = rest_length(b) - (x[std::size_t(b.j)] - x[std::size_t(b.i)]).norm();
    if (h > 0 && !loose_[std::size_t(b.i)] && !loose_[std::size_t(b.j)])
      out.add(ContactKind::Pair, b.i, b.j, r_star(b.i, b.j) * h, overlap(b.i, b.j));
  }
  for (const Contact& k : contacts_) {
    const double h = overlap(k.i, k.j);
    if (h > 0) out.add(ContactKind::Pair, k.i, k.j, r_star(k.i, k.j) * h, h);
  }
  return out;
}

ReductionCounts Reducer::counts() const {
  ReductionCounts c;
  if (share_) {  // the whole sample's: each bond and contact counted by one rank, each particle by its owner
    const ContactNetwork net = network();
    std::vector<long> v(5, 0);
    for (const Bond& b : bonds_)
      if (counts_here(b.i, b.j)) ++v[b.broken ? 1 : 0];
    for (const Contact& k : contacts_) v[2] += counts_here(k.i, k.j);
    for (std::size_t q = 0; q < net.size(); ++q) v[3] += counts_here(net.i[q], net.j[q]);
    if (!loose_.empty()) v[4] = std::count(loose_.begin(), loose_.begin() + s_.share.n_owned, char(1));
    group_.sum_in_place(v);
    c.bonds = v[0];
    c.bonds_broken = v[1];
    c.contacts = v[2];
    c.touching = v[3] - c.bonds;
    c.loose = v[4];
    c.detached_clusters = detached_;
    c.largest_cluster = largest_;
    return c;
  }
  for (const Bond& b : bonds_) {
    if (!b.broken) {
      ++c.bonds;
      continue;
    }
    ++c.bonds_broken;
  }
  c.contacts = long(contacts_.size());
  const ContactNetwork net = network();
  c.touching = long(net.size()) - c.bonds;
  c.loose = std::count(loose_.begin(), loose_.end(), char(1));
  c.detached_clusters = detached_;
  c.largest_cluster = largest_;
  return c;
}

}  // namespace sinter
