#include "assembly/null_space.hpp"

#include <algorithm>
#include <numeric>

namespace sinter {

namespace {
struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(int n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  }
  void unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};
}  // namespace

NullSpaceInfo analyze_null_space(int n, const ContactNetwork& net, bool plate_present) {
  // Union-find nodes: particles 0..n-1, plate n, ground (bottom plane) n+1.
  const int plate = n, ground = n + 1;
  UnionFind uf(n + 2);
  std::vector<int> degree(n, 0);
  bool plate_bonded = false;
  for (std::size_t c = 0; c < net.size(); ++c) {
    const int a = net.i[c];
    ++degree[a];
    switch (net.kind[c]) {
      case ContactKind::Pair:
        ++degree[net.j[c]];
        uf.unite(a, net.j[c]);
        break;
      case ContactKind::Bottom: uf.unite(a, ground); break;
      case ContactKind::Top:
        if (plate_present) {
          uf.unite(a, plate);
          plate_bonded = true;
        }
        break;
    }
  }
  NullSpaceInfo info;
  info.plate_free = !(plate_present && plate_bonded);
  info.component.assign(n + 1, -1);
  std::vector<int> root_label(n + 2, -1);
  std::vector<int> anchor;
  for (int a = 0; a < n; ++a) {
    if (degree[a] == 0) continue;
    const int r = uf.find(a);
    if (root_label[r] < 0) {
      root_label[r] = int(info.grounded.size());
      info.grounded.push_back(uf.find(ground) == r);
      info.cluster_size.push_back(0);
      anchor.push_back(a);  // smallest particle index of the cluster
    }
    info.component[a] = root_label[r];
    ++info.cluster_size[root_label[r]];
  }
  if (!info.plate_free) info.component[n] = root_label[uf.find(plate)];

  std::vector<int>& pin = info.pinned_dofs;
  for (int a = 0; a < n; ++a)
    if (degree[a] == 0) {
      ++info.isolated_particles;
      for (int d = 0; d < 3; ++d) pin.push_back(3 * a + d);
    }
  for (std::size_t k = 0; k < anchor.size(); ++k) {
    pin.push_back(3 * anchor[k]);
    pin.push_back(3 * anchor[k] + 1);
    if (!info.grounded[k]) {
      pin.push_back(3 * anchor[k] + 2);
      if (info.cluster_size[k] >= 2) ++info.floating_clusters;
    }
  }
  pin.push_back(3 * plate);
  pin.push_back(3 * plate + 1);
  if (info.plate_free) pin.push_back(3 * plate + 2);
  std::sort(pin.begin(), pin.end());
  return info;
}

void apply_pinning(const NullSpaceInfo& info, CsrMatrix& K, Eigen::VectorXd& F) {
  std::vector<char> pinned(K.n, 0);
  for (int d : info.pinned_dofs) pinned[d] = 1;
  double diag = 0.0;
  int count = 0;
  for (int r = 0; r < K.n; ++r)
    for (int k = K.rowptr[r]; k < K.rowptr[r + 1]; ++k)
      if (K.col[k] == r && K.val[k] != 0.0) {
        diag += K.val[k];
        ++count;
      }
  diag = count ? diag / count : 1.0;
  for (int r = 0; r < K.n; ++r) {
    for (int k = K.rowptr[r]; k < K.rowptr[r + 1]; ++k) {
      const int c = K.col[k];
      if (pinned[r] || pinned[c]) K.val[k] = (r == c) ? diag : 0.0;
    }
    if (pinned[r]) F[r] = 0.0;
  }
}

void remove_null_modes(const NullSpaceInfo& info, int n, Eigen::VectorXd& V) {
  const std::size_t ncl = info.grounded.size();
  std::vector<Eigen::Vector3d> mean(ncl, Eigen::Vector3d::Zero());
  for (int a = 0; a < n; ++a)
    if (info.component[a] >= 0) mean[info.component[a]] += V.segment<3>(3 * a);
  for (std::size_t k = 0; k < ncl; ++k) {
    mean[k] /= double(info.cluster_size[k]);
    if (info.grounded[k]) mean[k].z() = 0.0;
  }
  for (int a = 0; a < n; ++a) {
    const int k = info.component[a];
    if (k >= 0) V.segment<3>(3 * a) -= mean[k];
  }
  const int kp = info.component[n];
  if (kp >= 0) V[3 * n + 2] -= mean[kp].z();
  for (int d : info.pinned_dofs)
    if (d >= 3 * n) V[d] = 0.0;  // plate x, y (and z when free) stay put
}

}  // namespace sinter
