#include "models/powder.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sinter {

namespace {

/// Standard normal distribution function Φ(x).
double normal_cdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

}  // namespace

double Species::draw_diameter(Rng& rng) const {
  switch (distribution) {
    case SizeDistribution::Uniform: return diameter * (1.0 + spread * (2.0 * rng.uniform() - 1.0));
    case SizeDistribution::Lognormal: {
      // Rejection keeps the untruncated stream of draws unchanged; window_mass bounds the retries.
      for (;;) {
        const double d = diameter * std::exp(spread * rng.normal());
        if ((d_min <= 0 || d >= d_min) && (d_max <= 0 || d <= d_max)) return d;
      }
    }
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

double Species::window_mass() const {
  if (distribution != SizeDistribution::Lognormal || (d_min <= 0 && d_max <= 0)) return 1.0;
  if (spread <= 0) return (d_min <= 0 || diameter >= d_min) && (d_max <= 0 || diameter <= d_max) ? 1.0 : 0.0;
  const double lo = d_min > 0 ? normal_cdf(std::log(d_min / diameter) / spread) : 0.0;
  const double hi = d_max > 0 ? normal_cdf(std::log(d_max / diameter) / spread) : 1.0;
  return std::max(0.0, hi - lo);
}

double Species::moment(int k) const {
  switch (distribution) {
    case SizeDistribution::Uniform: {
      // E[D^k] for D uniform on [a, b] = (b^(k+1) − a^(k+1)) / ((k + 1) (b − a)).
      const double a = diameter * (1 - spread), b = diameter * (1 + spread);
      if (b - a <= 0) return std::pow(diameter, k);
      return (std::pow(b, k + 1) - std::pow(a, k + 1)) / ((k + 1) * (b - a));
    }
    case SizeDistribution::Lognormal: {
      const double s = spread, parent = std::pow(diameter, k) * std::exp(0.5 * k * k * s * s);
      if ((d_min <= 0 && d_max <= 0) || s <= 0) return parent;
      // Truncated to ln D in [α, β] (in units of σ about ln d): E[D^k] = d^k e^(k²σ²/2)
      // (Φ(β − kσ) − Φ(α − kσ)) / (Φ(β) − Φ(α)).
      const double inf = std::numeric_limits<double>::infinity();
      const double al = d_min > 0 ? std::log(d_min / diameter) / s : -inf;
      const double be = d_max > 0 ? std::log(d_max / diameter) / s : inf;
      return parent * (normal_cdf(be - k * s) - normal_cdf(al - k * s)) / (normal_cdf(be) - normal_cdf(al));
    }
    case SizeDistribution::Table: {
      double m = 0.0;
      for (std::size_t q = 0; q < table_diameters.size(); ++q) m += table_fractions[q] * std::pow(table_diameters[q], k);
      return m;
    }
  }
  return 0.0;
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
      if (d_min > 0 || d_max > 0) return c * moment(3);
      return c * std::pow(diameter, 3) * std::exp(4.5 * spread * spread);
    case SizeDistribution::Table: {
      double m = 0.0;
      for (std::size_t k = 0; k < table_diameters.size(); ++k) m += table_fractions[k] * std::pow(table_diameters[k], 3);
      return c * m;
    }
  }
  return 0.0;
}

double Species::largest_diameter() const {
  switch (distribution) {
    case SizeDistribution::Uniform: return diameter * (1 + spread);
    case SizeDistribution::Lognormal: return d_max > 0 ? d_max : diameter;
    case SizeDistribution::Table: return *std::max_element(table_diameters.begin(), table_diameters.end());
  }
  return diameter;
}

}  // namespace sinter
