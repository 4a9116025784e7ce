#pragma once
/// Powder description as data: species (material, size distribution, volume fraction) and layers.
#include <string>
#include <vector>

#include "core/random.hpp"

namespace sinter {

/// Size distribution of a species' diameters.
enum class SizeDistribution {
  Uniform,    ///< uniform on [d (1 − spread), d (1 + spread)]
  Lognormal,  ///< ln(D) normal with median d and standard deviation `spread`, optionally truncated to [d_min, d_max]
  Table       ///< user table of diameters and number fractions
};

/// One powder species of a layer.
struct Species {
  std::string name;
  int material = 0;             ///< index into the MaterialTable
  double diameter = 0.0;        ///< mean (uniform) or median (lognormal) diameter, m
  double spread = 0.0;          ///< relative half-width (uniform) or log standard deviation (lognormal)
  SizeDistribution distribution = SizeDistribution::Uniform;
  std::vector<double> table_diameters;  ///< m (Table only)
  std::vector<double> table_fractions;  ///< number fractions (Table only), sum 1
  double volume_fraction = 0.0;  ///< fraction of the layer's total solid volume (pore formers included)
  /// Truncation of a lognormal, m (0: none): diameters outside [d_min, d_max] are drawn again, so the
  /// distribution is the parent lognormal (median `diameter`, σ `spread`) conditioned on the window.
  double d_min = 0.0;
  double d_max = 0.0;  ///< m, 0: no upper bound

  /// Draws one diameter (m).
  double draw_diameter(Rng& rng) const;
  /// Mean particle volume of the distribution (m^3), by closed form.
  double mean_volume() const;
  /// E[D^k] of the distribution (m^k), by closed form (the truncated lognormal's moments included).
  double moment(int k) const;
  /// Share of the parent lognormal inside [d_min, d_max] (1 without truncation or for other distributions).
  double window_mass() const;
  /// Largest diameter the distribution can give (m); a lognormal without d_max: its median.
  double largest_diameter() const;
};

/// A layer of the stack (layers are stacked along z, the first at the bottom, next to the electrolyte).
struct Layer {
  std::string name;
  std::vector<Species> species;
  long particles = 0;            ///< particle count (pore formers included), or 0 ...
  double green_thickness = 0.0;  ///< ... the layer's green thickness after compaction and burn-out, m
};

}  // namespace sinter
