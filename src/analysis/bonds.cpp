#include "analysis/bonds.hpp"

#include <algorithm>
#include <cmath>

#include "assembly/cell_list.hpp"

namespace sinter {

double lens_radius(double ri, double rj, double d) {
  if (d >= ri + rj) return 0.0;
  if (d <= std::abs(ri - rj)) return std::min(ri, rj);  // one sphere inside the other
  const double x = (d * d + ri * ri - rj * rj) / (2.0 * d);  // centre i to the radical plane
  return std::sqrt(std::max(0.0, ri * ri - x * x));
}

double neck_length(double ri, double rj, double d, double a) {
  const double ci = std::sqrt(std::max(0.0, ri * ri - a * a));
  const double cj = std::sqrt(std::max(0.0, rj * rj - a * a));
  return std::max(0.0, d - ci - cj);
}

std::vector<Bond> analysis_bonds(const Sample& s, const ContactNetwork& net, const std::vector<bool>& skip) {
  std::vector<Bond> out;
  auto skipped = [&](int k) { return k >= 0 && !skip.empty() && skip[std::size_t(k)]; };
  if (net.size() > 0) {
    out.reserve(net.size());
    for (std::size_t c = 0; c < net.size(); ++c) {
      if (skipped(net.i[c]) || skipped(net.j[c])) continue;
      double rmax = s.p.radius[std::size_t(net.i[c])];
      if (net.j[c] >= 0) rmax = std::min(rmax, s.p.radius[std::size_t(net.j[c])]);
      out.push_back({net.i[c], net.j[c], net.kind[c], std::min(rmax, std::sqrt(std::max(0.0, net.a2[c])))});
    }
    return out;
  }
  const std::size_t n = s.p.size();
  if (n == 0) return out;
  CellList cells;
  cells.build(s.p.x, 2.0 * s.max_radius(), s.box.periodic_xy, s.box.lx, s.box.ly);
  cells.for_each_pair(s.p.x, [&](int i, int j, const Vec3& d) {
    if (skipped(i) || skipped(j)) return;
    const double a = lens_radius(s.p.radius[std::size_t(i)], s.p.radius[std::size_t(j)], d.norm());
    if (a > 0) out.push_back({i, j, ContactKind::Pair, a});
  });
  for (std::size_t k = 0; k < n; ++k) {
    if (skipped(int(k))) continue;
    const double r = s.p.radius[k], z = s.p.x[k].z();
    if (z < r) out.push_back({int(k), -1, ContactKind::Bottom, std::sqrt(std::max(0.0, r * r - z * z))});
    const double dz = s.box.top_z - z;
    if (s.box.top == TopMode::Plate && dz < r)
      out.push_back({int(k), -1, ContactKind::Top, std::sqrt(std::max(0.0, r * r - dz * dz))});
  }
  return out;
}

}  // namespace sinter
