#include "core/sample.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace sinter {

void Particles::filter(const std::vector<bool>& keep) {
  std::size_t k = 0;
  for (std::size_t i = 0; i < size(); ++i) {
    if (!keep[i]) continue;
    id[k] = id[i];
    x[k] = x[i];
    radius[k] = radius[i];
    material[k] = material[i];
    species[k] = species[i];
    layer[k] = layer[i];
    ++k;
  }
  id.resize(k);
  x.resize(k);
  radius.resize(k);
  material.resize(k);
  species.resize(k);
  layer.resize(k);
}

void Particles::reorder(const std::vector<std::size_t>& order) {
  auto permute = [&order](auto& v) {
    auto w = v;
    for (std::size_t k = 0; k < order.size(); ++k) w[k] = v[order[k]];
    v.swap(w);
  };
  permute(id);
  permute(x);
  permute(radius);
  permute(material);
  permute(species);
  permute(layer);
}

namespace {
/// Spreads the low 21 bits of v so that two zero bits separate each (for a 3D Morton code).
std::uint64_t spread3(std::uint64_t v) {
  v &= 0x1fffff;
  v = (v | v << 32) & 0x1f00000000ffffULL;
  v = (v | v << 16) & 0x1f0000ff0000ffULL;
  v = (v | v << 8) & 0x100f00f00f00f00fULL;
  v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
  v = (v | v << 2) & 0x1249249249249249ULL;
  return v;
}
/// Spreads the low 21 bits of v so that one zero bit separates each (for a 2-D Morton code).
std::uint64_t spread2(std::uint64_t v) {
  v &= 0x1fffff;
  v = (v | v << 16) & 0x0000ffff0000ffffULL;
  v = (v | v << 8) & 0x00ff00ff00ff00ffULL;
  v = (v | v << 4) & 0x0f0f0f0f0f0f0f0fULL;
  v = (v | v << 2) & 0x3333333333333333ULL;
  v = (v | v << 1) & 0x5555555555555555ULL;
  return v;
}
}  // namespace

std::uint64_t spatial_key(const Vec3& x, const Vec3& lo, double cell, SpatialOrder kind) {
  const Vec3 c = (x - lo) / cell;
  const auto cx = std::uint64_t(c.x()), cy = std::uint64_t(c.y()), cz = std::uint64_t(c.z());
  return kind == SpatialOrder::Morton ? spread3(cx) | spread3(cy) << 1 | spread3(cz) << 2
                                      : cz << 42 | spread2(cx) | spread2(cy) << 1;
}

std::vector<std::size_t> spatial_order(const Sample& s, SpatialOrder kind) {
  const std::size_t n = s.p.size();
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t(0));
  if (n == 0) return order;
  Vec3 lo = s.p.x[0];
  for (const Vec3& x : s.p.x) lo = lo.cwiseMin(x);
  const double cell = 2.0 * s.mean_radius();
  std::vector<std::uint64_t> key(n);
  for (std::size_t k = 0; k < n; ++k) key[k] = spatial_key(s.p.x[k], lo, cell, kind);
  // Ties by id: the order does not depend on how the particles were numbered before.
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return key[a] != key[b] ? key[a] < key[b] : s.p.id[a] < s.p.id[b];
  });
  return order;
}

double Sample::mean_radius() const {
  if (share.active) return share.mean_radius;
  if (p.size() == 0) return 0.0;
  return std::accumulate(p.radius.begin(), p.radius.end(), 0.0) / double(p.size());
}

double Sample::max_radius() const {
  if (share.active) return share.max_radius;
  return p.size() ? *std::max_element(p.radius.begin(), p.radius.end()) : 0.0;
}

double Sample::solid_volume() const {
  double v = 0.0;
  for (double r : p.radius) v += 4.0 / 3.0 * M_PI * r * r * r;
  return v;
}

}  // namespace sinter
