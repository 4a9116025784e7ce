#include "models/powder.hpp"

#include <cmath>

namespace sinter {

double Species::draw_diameter(Rng& rng) const {
  switch (distribution) {
    case SizeDistribution::Uniform: return diameter * (1.0 + spread * (2.0 * rng.uniform() - 1.0));
    case SizeDistribution::Lognormal: return diameter * std::exp(spread * rng.normal());
    case SizeDistribution::Table: {
      double u = rng.uniform(), acc = 0.0;
      for (std::size_t k = 0; k < table_diameters.size(); ++k) {
        acc += table_fractions[k];
        if (u < acc) return table_diameters[k];
      }
      return table_diameters.back();
    }
  }
  return diameter;
}

double Species::mean_volume() const {
  const double c = M_PI / 6.0;
  switch (distribution) {
    case SizeDistribution::Uniform: {
      // E[D^3] for D uniform on [a, b] = (b^4 − a^4) / (4 (b − a)).
      const double a = diameter * (1 - spread), b = diameter * (1 + spread);
      if (b - a <= 0) return c * diameter * diameter * diameter;
      return c * (std::pow(b, 4) - std::pow(a, 4)) / (4.0 * (b - a));
    }
    case SizeDistribution::Lognormal:
      return c * std::pow(diameter, 3) * std::exp(4.5 * spread * spread);
    case SizeDistribution::Table: {
      double m = 0.0;
      for (std::size_t k = 0; k < table_diameters.size(); ++k) m += table_fractions[k] * std::pow(table_diameters[k], 3);
      return c * m;
    }
  }
  return 0.0;
}

}  // namespace sinter
