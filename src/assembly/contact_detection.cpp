#include "assembly/contact_detection.hpp"

namespace sinter {

void ContactDetector::for_each_touching(
    const Sample& s, const std::function<void(ContactKind, int, int, const ContactGeometry&)>& fn) {
  const auto& x = s.p.x;
  const auto& r = s.p.radius;
  const double cut = 2.0 * s.max_radius();
  cells_.build(x, cut, s.box.periodic_xy, s.box.lx, s.box.ly);
  cells_.for_each_pair(x, [&](int i, int j, const Vec3& d) {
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
  for (std::size_t i = 0; i < x.size(); ++i) {
    ContactGeometry g = plane_geometry(ContactKind::Bottom, x[i], r[i], s.box.top_z);
    if (g.h > 0) fn(ContactKind::Bottom, int(i), -1, g);
    if (s.box.top == TopMode::Plate) {
      g = plane_geometry(ContactKind::Top, x[i], r[i], s.box.top_z);
      if (g.h > 0) fn(ContactKind::Top, int(i), -1, g);
    }
  }
}

int add_new_contacts(const Sample& s, ContactNetwork& net, ContactDetector& det,
                     const std::function<double(const ContactGeometry&, bool)>& bond_radius2) {
  int added = 0;
  det.for_each_touching(s, [&](ContactKind k, int i, int j, const ContactGeometry& g) {
    if (net.has(k, i, j)) return;
    net.add(k, i, j, bond_radius2(g, k != ContactKind::Pair), g.h);
    ++added;
  });
  return added;
}

}  // namespace sinter
