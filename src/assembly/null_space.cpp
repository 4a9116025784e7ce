#include "assembly/null_space.hpp"

#include <algorithm>
#include <numeric>

#include "core/union_find.hpp"

namespace sinter {

namespace {
// Labels the union-find roots of nodes [0, n) that have a bond; returns the anchors (smallest index).
std::vector<int> label(UnionFind& uf, int n, const std::vector<int>& degree, std::vector<int>& cluster,
                       std::vector<int>& size) {
  std::vector<int> root_label(uf.parent.size(), -1), anchor;
  cluster.assign(n, -1);
  for (int a = 0; a < n; ++a) {
    if (degree[a] == 0) continue;
    const int r = uf.find(a);
    if (root_label[r] < 0) {
      root_label[r] = int(anchor.size());
      anchor.push_back(a);
      size.push_back(0);
    }
    cluster[a] = root_label[r];
    ++size[root_label[r]];
  }
  return anchor;
}
}  // namespace

NullSpaceInfo analyze_null_space(int n, const ContactNetwork& net, bool plate_present, bool tangential_planes) {
  // xy: particles only, through particle bonds. z: particles, plate n, ground n+1, through all bonds.
  const int plate = n, ground = n + 1;
  UnionFind uxy(n), uz(n + 2);
  std::vector<int> degree(n, 0);
  std::vector<char> plane_bonded(n, 0);
  bool plate_bonded = false;
  for (std::size_t c = 0; c < net.size(); ++c) {
    const int a = net.i[c];
    ++degree[a];
    switch (net.kind[c]) {
      case ContactKind::Pair:
        ++degree[net.j[c]];
        uxy.unite(a, net.j[c]);
        uz.unite(a, net.j[c]);
        break;
      case ContactKind::Bottom:
        uz.unite(a, ground);
        plane_bonded[a] = 1;
        break;
      case ContactKind::Top:
        if (plate_present) {
          uz.unite(a, plate);
          plate_bonded = true;
          plane_bonded[a] = 1;
        }
        break;
    }
  }
  NullSpaceInfo info;
  info.plate_free = !(plate_present && plate_bonded);
  const std::vector<int> axy = label(uxy, n, degree, info.xy_cluster, info.xy_size);
  const std::vector<int> az = label(uz, n, degree, info.z_cluster, info.z_size);
  info.xy_label.assign(axy.begin(), axy.end());
  info.z_label.assign(az.begin(), az.end());
  info.xy_fixed.assign(axy.size(), false);
  if (tangential_planes)
    for (int a = 0; a < n; ++a)
      if (plane_bonded[a]) info.xy_fixed[info.xy_cluster[a]] = true;
  info.z_grounded.assign(az.size(), false);
  const int ground_root = uz.find(ground);
  for (std::size_t k = 0; k < az.size(); ++k) info.z_grounded[k] = uz.find(az[k]) == ground_root;
  info.z_cluster.push_back(-1);  // plate
  if (!info.plate_free) {
    for (std::size_t k = 0; k < az.size(); ++k)
      if (uz.find(az[k]) == uz.find(plate)) info.z_cluster[n] = int(k);
  }

  std::vector<int>& pin = info.pinned_dofs;
  for (int a = 0; a < n; ++a)
    if (degree[a] == 0) {
      ++info.isolated_particles;
      for (int d = 0; d < 3; ++d) pin.push_back(3 * a + d);
    }
  for (std::size_t k = 0; k < axy.size(); ++k)
    if (!info.xy_fixed[k]) {
      pin.push_back(3 * axy[k]);
      pin.push_back(3 * axy[k] + 1);
    }
  for (std::size_t k = 0; k < az.size(); ++k)
    if (!info.z_grounded[k]) {
      pin.push_back(3 * az[k] + 2);
      if (info.z_size[k] >= 2) ++info.floating_clusters;
    }
  pin.push_back(3 * plate);
  pin.push_back(3 * plate + 1);
  if (info.plate_free) pin.push_back(3 * plate + 2);
  std::sort(pin.begin(), pin.end());
  return info;
}

double apply_pinning(const NullSpaceInfo& info, CsrMatrix& K, const BlockPattern& pattern, Eigen::VectorXd& F,
                     SavedEntries* saved, const ProcessGroup& group) {
  if (saved) saved->clear();
  // F holds every unknown, or (a distributed state) only K's rows.
  const bool rows_only = F.size() == K.rows() && !K.all_rows();
  const NodeRange& own = pattern.owned();
  // The mean nonzero diagonal of the rows held (over the group's rows): three entries per node.
  double diag = 0.0;
  long count = 0;
  for (int a = own.begin; a < own.end; ++a) {
    const int p = pattern.offset(a, a), stride = pattern.row_stride(a);
    for (int r = 0; r < 3; ++r)
      if (const double v = K.val[std::size_t(p + r * (stride + 1))]; v != 0.0) {
        diag += v;
        ++count;
      }
  }
  diag = group.sum(diag);  // one process: the sums themselves
  count = group.sum(count);
  diag = count ? diag / double(count) : 1.0;
  // Only the pinned rows and the blocks in the pinned columns are visited, not the whole of K.
  const std::vector<int>& pin = info.pinned_dofs;  // sorted
  auto pinned = [&pin](int d) { return std::binary_search(pin.begin(), pin.end(), d); };
  auto set = [&](int e, double v) {
    if (saved) saved->emplace_back(e, K.val[std::size_t(e)]);
    K.val[std::size_t(e)] = v;
  };
  std::vector<int> rows;
  for (std::size_t q = 0; q < pin.size(); ++q) {
    const int d = pin[q], a = d / 3, c = d % 3;
    if (q > 0 && d == pin[q - 1]) continue;
    if (own.contains(a)) {  // the pinned row: the mean diagonal alone
      const int k = d - K.row0;
      for (int e = K.rowptr[std::size_t(k)]; e < K.rowptr[std::size_t(k) + 1]; ++e) set(e, K.col[std::size_t(e)] == d ? diag : 0.0);
      F[rows_only ? k : d] = 0.0;
    }
    // The pinned column, in the rows held that are not pinned themselves (those are done above).
    rows.clear();
    pattern.rows_with_block(a, rows);
    for (int b : rows) {
      const int p = pattern.offset(b, a), stride = pattern.row_stride(b);
      for (int r = 0; r < 3; ++r)
        if (!pinned(3 * b + r)) set(p + r * stride + c, 0.0);
    }
  }
  return diag;
}

void swap_entries(CsrMatrix& K, SavedEntries& saved) {
  for (auto& [k, v] : saved) std::swap(K.val[std::size_t(k)], v);
}

void remove_null_modes(const NullSpaceInfo& info, int n, Eigen::VectorXd& V) {
  std::vector<Eigen::Vector2d> mxy(info.xy_size.size(), Eigen::Vector2d::Zero());
  std::vector<double> mz(info.z_size.size(), 0.0);
  for (int a = 0; a < n; ++a) {
    if (info.xy_cluster[a] >= 0) mxy[info.xy_cluster[a]] += V.segment<2>(3 * a);
    if (info.z_cluster[a] >= 0) mz[info.z_cluster[a]] += V[3 * a + 2];
  }
  for (std::size_t k = 0; k < mxy.size(); ++k) mxy[k] = info.xy_fixed[k] ? Eigen::Vector2d::Zero().eval() : Eigen::Vector2d(mxy[k] / info.xy_size[k]);
  for (std::size_t k = 0; k < mz.size(); ++k) mz[k] = info.z_grounded[k] ? 0.0 : mz[k] / info.z_size[k];
  for (int a = 0; a < n; ++a) {
    if (info.xy_cluster[a] >= 0) V.segment<2>(3 * a) -= mxy[info.xy_cluster[a]];
    if (info.z_cluster[a] >= 0) V[3 * a + 2] -= mz[info.z_cluster[a]];
  }
  if (info.z_cluster[n] >= 0) V[3 * n + 2] -= mz[info.z_cluster[n]];
  for (int d : info.pinned_dofs)
    if (d >= 3 * n) V[d] = 0.0;  // plate x, y (and z when free) stay put
}

}  // namespace sinter
