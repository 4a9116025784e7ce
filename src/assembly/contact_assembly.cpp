#include "assembly/contact_assembly.hpp"

namespace sinter {

void ContactAssembler::prepare(int n, const ContactNetwork& net) {
  if (version_ == net.topology_version && n_particles_ == n) return;
  const int plate = n;
  std::vector<std::pair<int, int>> edges;
  edges.reserve(net.size());
  node_j_.resize(net.size());
  for (std::size_t c = 0; c < net.size(); ++c) {
    int j = -1;
    if (net.kind[c] == ContactKind::Pair) j = net.j[c];
    else if (net.kind[c] == ContactKind::Top) j = plate;
    node_j_[c] = j;
    if (j >= 0) edges.emplace_back(net.i[c], j);
  }
  pattern_.build(n + 1, edges, K_);
  off_.resize(net.size());
  for (std::size_t c = 0; c < net.size(); ++c) {
    const int i = net.i[c], j = node_j_[c];
    Offsets& o = off_[c];
    o.ii = pattern_.offset(i, i);
    o.si = pattern_.row_stride(i);
    if (j >= 0) {
      o.jj = pattern_.offset(j, j);
      o.ij = pattern_.offset(i, j);
      o.ji = pattern_.offset(j, i);
      o.sj = pattern_.row_stride(j);
    } else {
      o.jj = o.ij = o.ji = -1;
      o.sj = 0;
    }
  }
  version_ = net.topology_version;
  n_particles_ = n;
}

}  // namespace sinter
