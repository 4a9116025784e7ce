#pragma once
// Helpers shared by the reduction tests: bonded clusters of NiO/YSZ particles.
#include <cstdint>
#include <random>

#include "assembly/contact_network.hpp"
#include "core/sample.hpp"
#include "models/materials.hpp"

namespace sinter::test {

/// Mean particle radius of the reduction test clusters, m.
inline constexpr double kClusterRadius = 0.25e-6;

/// NiO (2 GPa, docs/physics.md §6, bond strength `nio_strength` Pa) and YSZ (220 GPa, unbreakable), indices 0, 1.
inline MaterialTable nio_ysz_elastic(double nio_strength) {
  MaterialTable m;
  Material nio{"NiO", Phase::Electronic, 6670.0, {}};
  nio.elastic.youngs_modulus = 2e9;
  nio.elastic.strength = nio_strength;
  Material ysz{"YSZ", Phase::Ionic, 5900.0, {}};
  m.items = {nio, ysz};
  return m;
}

/// Bonds every overlapping pair, with the geometric bond radius (the lens radius).
inline ContactNetwork bond_overlaps(const Sample& s) {
  ContactNetwork net;
  for (std::size_t i = 0; i < s.p.size(); ++i)
    for (std::size_t j = i + 1; j < s.p.size(); ++j) {
      const double l = (s.p.x[j] - s.p.x[i]).norm(), ri = s.p.radius[i], rj = s.p.radius[j];
      if (l >= ri + rj) continue;
      const double ci = (l * l + ri * ri - rj * rj) / (2 * l);
      net.add(ContactKind::Pair, int(i), int(j), ri * ri - ci * ci, ri + rj - l);
    }
  return net;
}

/// A jittered cubic n×n×n cluster of mixed NiO/YSZ particles (every third YSZ), ids from first_id.
inline Sample jittered_cluster(int n, unsigned seed, std::int64_t first_id = 0) {
  const double R = kClusterRadius;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Sample s;
  std::int64_t id = first_id;
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b)
      for (int c = 0; c < n; ++c) {
        const Vec3 x = 1.9 * R * Vec3(a, b, c) + 0.04 * R * Vec3(u(rng), u(rng), u(rng));
        s.p.add(id, x, R * (1.0 + 0.05 * u(rng)), (a + b + c) % 3 == 0 ? 1 : 0, 0, 0);
        ++id;
      }
  return s;
}

}  // namespace sinter::test
