#include "analysis/section.hpp"

#include <cmath>

#include "parallel/partition.hpp"

namespace sinter {

std::vector<SectionDisk> section_disks(const Sample& s, const MaterialTable& mats, const std::vector<Bond>& bonds,
                                       int axis, double position) {
  std::vector<int> coord(s.p.size(), 0);
  for (const Bond& b : bonds)
    if (b.kind == ContactKind::Pair) {
      ++coord[std::size_t(b.i)];
      ++coord[std::size_t(b.j)];
    }
  const int ua = axis == 0 ? 1 : 0, va = axis == 2 ? 1 : 2;
  std::vector<SectionDisk> out;
  const std::size_t own = std::size_t(owned_count(s));
  for (std::size_t k = 0; k < own; ++k) {
    if (mats.items[std::size_t(s.p.material[k])].phase == Phase::Fugitive) continue;
    const double d = s.p.x[k][axis] - position, r = s.p.radius[k];
    if (std::abs(d) >= r) continue;
    out.push_back({s.p.x[k][ua], s.p.x[k][va], std::sqrt(r * r - d * d), s.p.material[k], coord[k], s.p.id[k]});
  }
  return out;
}

}  // namespace sinter
