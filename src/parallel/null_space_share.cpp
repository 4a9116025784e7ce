// The null-space analysis of a distributed sample (assembly/null_space.hpp): clusters by a union-find
// on each rank's contacts, joined across ranks by agreeing on each cluster's smallest global node.
#include <algorithm>
#include <array>
#include <cstring>
#include <limits>
#include <map>
#include <numeric>

#include "parallel/null_space_share.hpp"
#include "core/union_find.hpp"
#include "parallel/share_clusters.hpp"
#include "core/error.hpp"

namespace sinter {

namespace {
/// The pinned dofs (global numbering) of the local nodes and of the local clusters' anchors, and
/// the whole sample's counts of isolated particles and floating clusters (collective). pxy, pz: every
/// local particle's cluster labels (−1: no bond at all).
void pin_dofs(const Sample& s, const std::vector<long>& pxy, const std::vector<long>& pz, const ProcessGroup& g,
              NullSpaceInfo& info) {
  const Share& sh = s.share;
  const int n = int(s.p.size()), n_own = sh.n_owned, N = sh.n_global;
  std::vector<int>& pin = info.pinned_dofs;
  long isolated = 0, floating = 0;
  for (int a = 0; a < n; ++a)
    if (pxy[std::size_t(a)] < 0 && pz[std::size_t(a)] < 0) {
      if (a < n_own) ++isolated;
      const int gnode = sh.global_node(a, n);
      for (int d = 0; d < 3; ++d) pin.push_back(3 * gnode + d);
    }
  for (std::size_t k = 0; k < info.xy_label.size(); ++k)
    if (!info.xy_fixed[k]) {
      pin.push_back(int(3 * info.xy_label[k]));
      pin.push_back(int(3 * info.xy_label[k] + 1));
    }
  for (std::size_t k = 0; k < info.z_label.size(); ++k)
    if (!info.z_grounded[k]) {
      pin.push_back(int(3 * info.z_label[k] + 2));
      const bool mine = info.z_label[k] >= sh.owned_begin && info.z_label[k] < sh.owned_begin + n_own;
      if (mine && info.z_size[k] >= 2) ++floating;
    }
  pin.push_back(3 * N);
  pin.push_back(3 * N + 1);
  if (info.plate_free) pin.push_back(3 * N + 2);
  std::sort(pin.begin(), pin.end());
  pin.erase(std::unique(pin.begin(), pin.end()), pin.end());
  info.isolated_particles = int(g.sum(isolated));
  info.floating_clusters = int(g.sum(floating));
}
}  // namespace

NullSpaceInfo analyze_null_space(const Sample& s, const ContactNetwork& net, bool plate_present,
                                 bool tangential_planes, const ProcessGroup& g) {
  const Share& sh = s.share;
  if (!sh.active) return analyze_null_space(int(s.p.size()), net, plate_present, tangential_planes);
  const int n = int(s.p.size()), n_own = sh.n_owned, N = sh.n_global;
  const int plate = n, ground = n + 1;
  UnionFind uxy(n), uz(n + 2);
  std::vector<int> degree(std::size_t(n), 0);
  std::vector<char> plane_bonded(std::size_t(n), 0);
  bool plate_bonded = false;
  for (std::size_t c = 0; c < net.size(); ++c) {
    const int a = net.i[c];
    ++degree[std::size_t(a)];
    switch (net.kind[c]) {
      case ContactKind::Pair:
        ++degree[std::size_t(net.j[c])];
        uxy.unite(a, net.j[c]);
        uz.unite(a, net.j[c]);
        break;
      case ContactKind::Bottom:
        uz.unite(a, ground);
        plane_bonded[std::size_t(a)] = 1;
        break;
      case ContactKind::Top:
        if (plate_present) {
          uz.unite(a, plate);
          plate_bonded = true;
          plane_bonded[std::size_t(a)] = 1;
        }
        break;
    }
  }
  plate_bonded = g.max(plate_bonded ? 1.0 : 0.0) > 0.0;
  const Owners own{g, N + 1};
  int rounds_xy = 0, rounds_z = 0;
  const std::vector<long> lxy = agree_labels(uxy, s, {}, own, g, nullptr, &rounds_xy);
  const std::vector<long> lz = agree_labels(uz, s, {plate, ground}, own, g, nullptr, &rounds_z);

  // Every local particle's cluster labels (the owners' for the ghosts; −1: no bond at all).
  std::vector<long> pxy(std::size_t(n), -1), pz(std::size_t(n), -1);
  for (int a = 0; a < n_own; ++a)
    if (degree[std::size_t(a)] > 0) {
      pxy[std::size_t(a)] = lxy[std::size_t(a)];
      pz[std::size_t(a)] = lz[std::size_t(a)];
    }
  {
    const std::vector<long> own_xy(pxy.begin(), pxy.begin() + n_own), own_z(pz.begin(), pz.begin() + n_own);
    const std::vector<long> gxy = ghost_values(s, own_xy, own, g), gz = ghost_values(s, own_z, own, g);
    for (int a = n_own; a < n; ++a) {
      pxy[std::size_t(a)] = gxy[std::size_t(a - n_own)];
      pz[std::size_t(a)] = gz[std::size_t(a - n_own)];
    }
  }
  const long ground_label = lz[std::size_t(ground)];
  const long plate_label = plate_bonded ? lz[std::size_t(plate)] : -1;

  NullSpaceInfo info;
  info.label_rounds = std::max(rounds_xy, rounds_z);
  info.plate_free = !(plate_present && plate_bonded);
  // Local clusters, in ascending label; their global sizes and flags from the labels' owners.
  auto make_clusters = [&](const std::vector<long>& per, long extra, std::vector<long>& labels, std::vector<int>& cl) {
    labels.clear();
    for (long l : per)
      if (l >= 0) labels.push_back(l);
    if (extra >= 0 && extra != kNoLabel) labels.push_back(extra);
    std::sort(labels.begin(), labels.end());
    labels.erase(std::unique(labels.begin(), labels.end()), labels.end());
    cl.assign(std::size_t(n), -1);
    for (int a = 0; a < n; ++a)
      if (per[std::size_t(a)] >= 0)
        cl[std::size_t(a)] = int(std::lower_bound(labels.begin(), labels.end(), per[std::size_t(a)]) - labels.begin());
  };
  make_clusters(pxy, -1, info.xy_label, info.xy_cluster);
  make_clusters(pz, plate_label, info.z_label, info.z_cluster);
  {
    std::vector<std::array<double, 2>> v(info.xy_label.size(), {0.0, 0.0});
    for (int a = 0; a < n_own; ++a)
      if (const int k = info.xy_cluster[std::size_t(a)]; k >= 0) {
        v[std::size_t(k)][0] += 1.0;
        if (tangential_planes && plane_bonded[std::size_t(a)]) v[std::size_t(k)][1] = 1.0;
      }
    const auto t = total_by_owner<2>(info.xy_label, v, own, g);
    for (const auto& x : t) {
      info.xy_size.push_back(int(x[0]));
      info.xy_fixed.push_back(x[1] > 0.0);
    }
  }
  {
    std::vector<std::array<double, 1>> v(info.z_label.size(), {0.0});
    for (int a = 0; a < n_own; ++a)
      if (const int k = info.z_cluster[std::size_t(a)]; k >= 0) v[std::size_t(k)][0] += 1.0;
    const auto t = total_by_owner<1>(info.z_label, v, own, g);
    for (std::size_t k = 0; k < t.size(); ++k) {
      info.z_size.push_back(int(t[k][0]));
      info.z_grounded.push_back(info.z_label[k] == ground_label);
    }
  }
  info.z_cluster.push_back(-1);  // the plate
  if (plate_label >= 0)
    info.z_cluster[std::size_t(n)] =
        int(std::lower_bound(info.z_label.begin(), info.z_label.end(), plate_label) - info.z_label.begin());

  pin_dofs(s, pxy, pz, g, info);
  return info;
}

void remove_null_modes(const NullSpaceInfo& info, const Sample& s, Eigen::VectorXd& V, const ProcessGroup& g) {
  const Share& sh = s.share;
  const int n = int(s.p.size());
  if (!sh.active) return remove_null_modes(info, n, V);
  const Owners own{g, sh.n_global + 1};
  std::vector<std::array<double, 2>> sxy(info.xy_label.size(), {0.0, 0.0});
  std::vector<std::array<double, 1>> sz(info.z_label.size(), {0.0});
  for (int a = 0; a < sh.n_owned; ++a) {
    if (const int k = info.xy_cluster[std::size_t(a)]; k >= 0) {
      sxy[std::size_t(k)][0] += V[3 * a];
      sxy[std::size_t(k)][1] += V[3 * a + 1];
    }
    if (const int k = info.z_cluster[std::size_t(a)]; k >= 0) sz[std::size_t(k)][0] += V[3 * a + 2];
  }
  const auto txy = total_by_owner<2>(info.xy_label, sxy, own, g);
  const auto tz = total_by_owner<1>(info.z_label, sz, own, g);
  std::vector<Eigen::Vector2d> mxy(txy.size());
  std::vector<double> mz(tz.size());
  for (std::size_t k = 0; k < mxy.size(); ++k)
    mxy[k] = info.xy_fixed[k] ? Eigen::Vector2d::Zero().eval()
                              : Eigen::Vector2d(txy[k][0] / info.xy_size[k], txy[k][1] / info.xy_size[k]);
  for (std::size_t k = 0; k < mz.size(); ++k) mz[k] = info.z_grounded[k] ? 0.0 : tz[k][0] / info.z_size[k];
  for (int a = 0; a < n; ++a) {
    if (const int k = info.xy_cluster[std::size_t(a)]; k >= 0) V.segment<2>(3 * a) -= mxy[std::size_t(k)];
    if (const int k = info.z_cluster[std::size_t(a)]; k >= 0) V[3 * a + 2] -= mz[std::size_t(k)];
  }
  if (const int k = info.z_cluster[std::size_t(n)]; k >= 0) V[3 * n + 2] -= mz[std::size_t(k)];
  const int N = sh.n_global;
  for (int d : info.pinned_dofs)
    if (d >= 3 * N) V[3 * n + (d - 3 * N)] = 0.0;  // plate x, y (and z when free) stay put
}

}  // namespace sinter
