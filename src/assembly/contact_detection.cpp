#include "assembly/contact_detection.hpp"

#include <algorithm>

namespace sinter {

void ContactDetector::for_each_touching(
    const Sample& s, const std::function<void(ContactKind, int, int, const ContactGeometry&)>& fn,
    const ProcessGroup& group) {
  const auto& x = s.p.x;
  const auto& r = s.p.radius;
  const double cut = 2.0 * s.max_radius();
  cells_.build(x, cut, s.box.periodic_xy, s.box.lx, s.box.ly);
  const auto [c0, c1] = cells_.cell_range(group.rank(), group.size());
  const NodeRange own = group.owned_particles(int(x.size()));
  cells_.for_each_pair(x, c0, c1, nullptr, [&](int i, int j, const Vec3& d) {
    const double rr = r[i] + r[j];
    const double d2 = d.squaredNorm();
    if (d2 >= rr * rr) return;
    ContactGeometry g;
    const double dist = std::sqrt(d2);
    g.n = d / dist;
    g.h = rr - dist;
    g.r_star = r[i] * r[j] / rr;
    fn(ContactKind::Pair, i, j, g);
  });
  for (std::size_t i = std::size_t(own.begin); i < std::size_t(own.end); ++i) {
    ContactGeometry g = plane_geometry(ContactKind::Bottom, x[i], r[i], s.box.top_z);
    if (g.h > 0) fn(ContactKind::Bottom, int(i), -1, g);
    if (s.box.top == TopMode::Plate) {
      g = plane_geometry(ContactKind::Top, x[i], r[i], s.box.top_z);
      if (g.h > 0) fn(ContactKind::Top, int(i), -1, g);
    }
  }
}

namespace {
/// A share's search: the pairs with an owned end and the plane contacts of its own particles, oriented
/// and ordered by global node (pairs, then planes), so that two ranks holding one pair add it alike.
int add_new_contacts_share(const Sample& s, ContactNetwork& net, ContactDetector& det,
                           const std::function<double(const ContactGeometry&, bool)>& bond_radius2) {
  const Share& sh = s.share;
  const int n = int(s.p.size());
  struct Fresh {
    bool plane;
    int gi, gj;
    ContactKind k;
    int i, j;
    double a2, h;
  };
  std::vector<Fresh> fresh;
  det.for_each_touching(s, [&](ContactKind k, int i, int j, const ContactGeometry& g) {
    const bool plane = k != ContactKind::Pair;
    if (i >= sh.n_owned && (plane || j >= sh.n_owned)) return;
    if (net.has(k, i, j) || (!plane && net.has(k, j, i))) return;
    int gi = sh.global_node(i, n), gj = plane ? -1 : sh.global_node(j, n);
    if (!plane && gi > gj) {
      std::swap(i, j);
      std::swap(gi, gj);
    }
    fresh.push_back({plane, gi, gj, k, i, j, bond_radius2(g, plane), g.h});
  });
  std::sort(fresh.begin(), fresh.end(), [](const Fresh& a, const Fresh& b) {
    if (a.plane != b.plane) return b.plane;
    if (a.gi != b.gi) return a.gi < b.gi;
    if (a.gj != b.gj) return a.gj < b.gj;
    return a.k < b.k;
  });
  for (const Fresh& f : fresh) net.add(f.k, f.i, f.j, f.a2, f.h);
  return int(fresh.size());
}
}  // namespace

int add_new_contacts(const Sample& s, ContactNetwork& net, ContactDetector& det,
                     const std::function<double(const ContactGeometry&, bool)>& bond_radius2,
                     const ProcessGroup& group) {
  if (s.share.active) return add_new_contacts_share(s, net, det, bond_radius2);
  int added = 0;
  // This rank's new pair and plane contacts (kind, i, j; a², h), shared in rank order: all the pairs,
  // then all the planes, as the serial enumeration has them (one process: its own, in that order).
  std::vector<std::int64_t> pair_ids, plane_ids;
  std::vector<double> pair_vals, plane_vals;
  det.for_each_touching(
      s,
      [&](ContactKind k, int i, int j, const ContactGeometry& g) {
        if (net.has(k, i, j)) return;
        const bool plane = k != ContactKind::Pair;
        auto& ids = plane ? plane_ids : pair_ids;
        auto& vals = plane ? plane_vals : pair_vals;
        ids.insert(ids.end(), {std::int64_t(k), i, j});
        vals.insert(vals.end(), {bond_radius2(g, plane), g.h});
      },
      group);
  for (const auto* part : {&pair_ids, &plane_ids}) {
    const std::vector<std::int64_t> ids = group.all_of(*part);
    const std::vector<double> vals = group.all_of(part == &pair_ids ? pair_vals : plane_vals);
    for (std::size_t q = 0; 3 * q < ids.size(); ++q) {
      net.add(ContactKind(ids[3 * q]), int(ids[3 * q + 1]), int(ids[3 * q + 2]), vals[2 * q], vals[2 * q + 1]);
      ++added;
    }
  }
  return added;
}

}  // namespace sinter
