#include "assembly/contact_assembly.hpp"

#include <algorithm>

#include "core/domain.hpp"
#include "core/storage.hpp"

namespace sinter {

namespace {
int node_j(const ContactNetwork& net, std::size_t c, int plate) {
  if (net.kind[c] == ContactKind::Pair) return net.j[c];
  return net.kind[c] == ContactKind::Top ? plate : -1;
}
}  // namespace

void near_pairs(const Sample& s, double skin, std::vector<std::pair<int, int>>& edges) {
  const int n = int(s.p.size()), plate = n;
  if (n == 0) return;
  CellList cells;
  cells.build(s.p.x, 2.0 * s.max_radius() + skin, s.box.periodic_xy, s.box.lx, s.box.ly);
  cells.for_each_pair(s.p.x, [&](int i, int j, const Vec3& d) {
    const double reach = s.p.radius[i] + s.p.radius[j] + skin;
    if (d.squaredNorm() < reach * reach) edges.emplace_back(i, j);
  });
  if (s.box.top == TopMode::Plate)
    for (int i = 0; i < n; ++i)
      if (s.box.top_z - s.p.x[i].z() < s.p.radius[i] + skin) edges.emplace_back(i, plate);
}

void ContactAssembler::map_ends(const Sample& s, const ContactNetwork& net) {
  const Share& sh = s.share;
  share_ = sh.active;
  if (!share_) {
    std::vector<int>().swap(gi_);
    return;
  }
  const int n = int(s.p.size());
  resize_growing(gi_, net.size());
  resize_growing(gj_, net.size());
  for (std::size_t c = 0; c < net.size(); ++c) {
    gi_[c] = sh.global_node(net.i[c], n);
    gj_[c] = net.kind[c] == ContactKind::Pair ? sh.global_node(net.j[c], n)
             : net.kind[c] == ContactKind::Top ? sh.n_global
                                               : -1;
  }
}

void ContactAssembler::prepare(const Sample& s, const ContactNetwork& net, const std::function<void()>& before_rebuild) {
  const Domain dom(s, group_);
  const int n = dom.n_global();  // particles of the whole sample
  bool rebuild_needed = n_particles_ != n || share_ != s.share.active;
  bool changed = version_ != net.topology_version;  // the same on every rank holding the whole network
  changed = dom.max(changed ? 1.0 : 0.0) > 0.0;    // shares differ
  if (!rebuild_needed && !changed) return;
  map_ends(s, net);
  const NodeRange& own = pattern_.owned();
  for (std::size_t c = 0; c < net.size() && !rebuild_needed; ++c) {
    const int i = end_i(net, c), j = share_ ? gj_[c] : node_j(net, c, n);
    if (!couples(j, n)) continue;
    // The pattern holds an edge in the row of each owned end: one look, in a row held here.
    const bool held = own.contains(i) ? pattern_.has(i, j) : !own.contains(j) || pattern_.has(j, i);
    if (!held) rebuild_needed = true;
  }
  // A new pattern is a new parallel matrix: every rank rebuilds when any rank must.
  rebuild_needed = group_.max(rebuild_needed ? 1.0 : 0.0) > 0.0;
  if (rebuild_needed) {
    if (before_rebuild) before_rebuild();
    rebuild(s, net);
  } else {
    compute_offsets(net);
  }
}

void ContactAssembler::rebuild(const Sample& s, const ContactNetwork& net) {
  const Domain dom(s, group_);
  const int n = dom.n_global(), plate = n;
  free_matrix();  // the old arrays go first, so that a step's peak never holds two patterns (K is a third of it)
  std::vector<std::pair<int, int>> edges;
  edges.reserve(2 * net.size());
  for (std::size_t c = 0; c < net.size(); ++c) {
    const int j = share_ ? gj_[c] : node_j(net, c, plate);
    if (couples(j, plate)) edges.emplace_back(end_i(net, c), j);
  }
  if (skin_ > 0) {
    const std::size_t first = edges.size();
    near_pairs(s, skin_, edges);
    for (std::size_t e = first; e < edges.size(); ++e)  // local to global nodes (the plate is local node n_local)
      edges[e] = {dom.global_node(edges[e].first), dom.global_node(edges[e].second)};
    if (decouple_plate_)
      edges.erase(std::remove_if(edges.begin() + long(first), edges.end(),
                                 [&](const std::pair<int, int>& e) { return !couples(e.second, plate); }),
                  edges.end());
  }
  pattern_.build(n + 1, edges, K_, group_.owned_nodes(n + 1));
  n_particles_ = n;
  ++rebuilds_;
  compute_offsets(net);
}

void ContactAssembler::free_matrix() {
  std::vector<int>().swap(K_.rowptr);
  std::vector<int>().swap(K_.col);
  std::vector<double>().swap(K_.val);
}

void ContactAssembler::release() {
  invalidate();
  free_matrix();
  std::vector<Offsets>().swap(off_);
  std::vector<int>().swap(node_j_);
  std::vector<int>().swap(local_);
  std::vector<int>().swap(op_i_);
  std::vector<int>().swap(op_j_);
  std::vector<int>().swap(op_pos_);
  std::vector<int>().swap(op_start_);
  std::vector<int>().swap(gi_);
  std::vector<int>().swap(gj_);
  op_.release();
}

void ContactAssembler::compute_offsets(const ContactNetwork& net) {
  const int plate = n_particles_;
  const NodeRange& own = pattern_.owned();
  resize_growing(off_, net.size());
  resize_growing(node_j_, net.size());
  local_.clear();
  for (std::size_t c = 0; c < net.size(); ++c) {
    const int i = end_i(net, c), j = share_ ? gj_[c] : node_j(net, c, plate);
    node_j_[c] = j;
    Offsets& o = off_[c];
    o = Offsets{-1, -1, -1, -1, 0, 0};
    const bool mine_i = own.contains(i), mine_j = j >= 0 && own.contains(j);
    if (mine_i) {
      o.ii = pattern_.offset(i, i);
      o.si = pattern_.row_stride(i);
      if (couples(j, plate)) o.ij = pattern_.offset(i, j);
    }
    if (mine_j) {
      o.jj = pattern_.offset(j, j);
      if (couples(j, plate)) o.ji = pattern_.offset(j, i);
      o.sj = pattern_.row_stride(j);
    }
    if (!group_.serial() && (mine_i || mine_j)) push_back_growing(local_, int(c));
  }
  if (record_op_ && !group_.serial()) {
    // The operator's local numbering: owned nodes, then the other ends of the rank's contacts.
    std::vector<int> ghosts;
    for (int c : local_) {
      const int i = end_i(net, std::size_t(c)), j = node_j_[std::size_t(c)];
      if (!own.contains(i)) ghosts.push_back(i);
      if (j >= 0 && !own.contains(j)) ghosts.push_back(j);
    }
    std::sort(ghosts.begin(), ghosts.end());
    ghosts.erase(std::unique(ghosts.begin(), ghosts.end()), ghosts.end());
    op_.set_layout(own, std::move(ghosts));
    op_i_.resize(local_.size());
    op_j_.resize(local_.size());
    for (std::size_t q = 0; q < local_.size(); ++q) {
      const std::size_t c = std::size_t(local_[q]);
      op_i_[q] = op_.local_node(end_i(net, c));
      op_j_[q] = node_j_[c] >= 0 ? op_.local_node(node_j_[c]) : -1;
    }
  }
  if (record_op_) {
    // The operator's order: by the lower (local) node of each contact, stable (a counting sort),
    // so that a product walks x and y along the spatial numbering instead of the network's order.
    const bool all = group_.serial();
    const std::size_t count = all ? net.size() : local_.size();
    const int nodes = all ? n_particles_ + 1 : own.size() + int(op_.ghosts().size());
    op_nodes_ = nodes;
    std::vector<int>& start = op_start_;
    start.assign(std::size_t(nodes) + 1, 0);
    op_pos_.resize(count);
    for (std::size_t q = 0; q < count; ++q) {
      const int i = all ? net.i[q] : op_i_[q], j = all ? node_j_[q] : op_j_[q];
      op_pos_[q] = j >= 0 ? std::min(i, j) : i;
      ++start[std::size_t(op_pos_[q]) + 1];
    }
    for (std::size_t a = 0; a < std::size_t(nodes); ++a) start[a + 1] += start[a];
    for (std::size_t q = 0; q < count; ++q) op_pos_[q] = start[std::size_t(op_pos_[q])]++;
  }
  version_ = net.topology_version;
}

}  // namespace sinter
