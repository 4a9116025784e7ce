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

double Sample::mean_radius() const {
  if (p.size() == 0) return 0.0;
  return std::accumulate(p.radius.begin(), p.radius.end(), 0.0) / double(p.size());
}

double Sample::max_radius() const {
  return p.size() ? *std::max_element(p.radius.begin(), p.radius.end()) : 0.0;
}

double Sample::solid_volume() const {
  double v = 0.0;
  for (double r : p.radius) v += 4.0 / 3.0 * M_PI * r * r * r;
  return v;
}

}  // namespace sinter
