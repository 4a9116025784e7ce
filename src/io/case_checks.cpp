#include "io/case_checks.hpp"
#include "core/number_text.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "solvers/green_packing.hpp"

namespace sinter {

namespace {

bool fugitive(const CaseSettings& cs, const Species& sp) {
  return cs.materials.items[std::size_t(sp.material)].phase == Phase::Fugitive;
}

/// The green thickness (m) a layer of n particles of this composition has (the inverse of
/// stack_counts' count for a given thickness); w: Σ f_k / v_k (1/m^3).
double thickness_of(const CaseSettings& cs, double n, double w, double fugitive_fraction) {
  return n / w * (1 - fugitive_fraction) / ((1 - cs.packing.porosity) * cs.packing.lx * cs.packing.ly);
}

/// The smallest diameter a species is described by (m): its median, mean or smallest table entry.
double smallest_diameter(const Species& sp) {
  if (sp.distribution == SizeDistribution::Table)
    return *std::min_element(sp.table_diameters.begin(), sp.table_diameters.end());
  return sp.diameter;
}

/// Warns when v lies outside [lo, hi] ("v unit is outside range, the range of what").
void warn_range(const TomlSection& t, const std::string& key, double v, double lo, double hi, const std::string& unit,
                const std::string& range, const std::string& what) {
  if (v >= lo && v <= hi) return;
  t.warn(key, number_text(v) + " " + unit + " is outside " + range + ", the range of " + what);
}

}  // namespace

void check_composition(const CaseSettings& cs, const std::vector<LayerKeys>& keys) {
  for (std::size_t l = 0; l < cs.layers.size(); ++l) {
    const Layer& layer = cs.layers[l];
    double fug = 0.0;
    for (const Species& sp : layer.species)
      if (fugitive(cs, sp)) fug += sp.volume_fraction;
    if (!(fug < 1.0))
      keys[l].species[0].fail("material", "layer \"" + layer.name + "\" has no species that stays (all are fugitive)");
  }
  const std::vector<std::vector<long>> counts = stack_counts(cs.layers, cs.materials, cs.packing);
  for (std::size_t l = 0; l < cs.layers.size(); ++l) {
    const Layer& layer = cs.layers[l];
    double fug = 0.0, w = 0.0;
    long total = 0;
    for (std::size_t k = 0; k < layer.species.size(); ++k) {
      if (fugitive(cs, layer.species[k])) fug += layer.species[k].volume_fraction;
      w += layer.species[k].volume_fraction / layer.species[k].mean_volume();
      total += counts[l][k];
    }
    for (std::size_t k = 0; k < layer.species.size(); ++k) {
      if (counts[l][k] > 0) continue;
      const Species& sp = layer.species[k];
      const double share = sp.volume_fraction / sp.mean_volume() / w;  // by number
      const long need = long(std::ceil(1.0 / share));
      std::string msg = "species \"" + sp.name + "\" would get no particle: it is " + number_text(100 * share) +
                        " % of the particles by number and layer \"" + layer.name + "\" has " +
                        std::to_string(total) + "; it needs at least " + std::to_string(need) + " particles";
      if (layer.particles == 0)
        msg += " (a green thickness of at least " + number_text(thickness_of(cs, double(need), w, fug)) + " m)";
      keys[l].species[k].fail("volume_fraction", msg);
    }
  }
}

void check_geometry(const CaseSettings& cs, const std::vector<LayerKeys>& keys, const TomlSection& box) {
  const std::vector<std::vector<long>> counts = stack_counts(cs.layers, cs.materials, cs.packing);
  double d_big = 0.0, kept = 0.0;
  std::string big;
  for (std::size_t l = 0; l < cs.layers.size(); ++l)
    for (std::size_t k = 0; k < cs.layers[l].species.size(); ++k) {
      const Species& sp = cs.layers[l].species[k];
      if (sp.largest_diameter() > d_big) {
        d_big = sp.largest_diameter();
        big = sp.name;
      }
      if (!fugitive(cs, sp)) kept += double(counts[l][k]) * sp.mean_volume();
    }
  const double lx = cs.packing.lx, ly = cs.packing.ly;
  if (!(3.0 * d_big <= std::min(lx, ly)))
    box.fail(ly < lx ? "lateral_size_y" : "lateral_size",
             "the box must be at least 3 largest-particle diameters wide: species \"" + big + "\" reaches " +
                 number_text(d_big) + " m, so at least " + number_text(3.0 * d_big) + " m, got " + number_text(std::min(lx, ly)) + " m");
  const double h = kept / ((1 - cs.packing.porosity) * lx * ly);
  if (!(h > d_big))
    keys.back().size.fail(keys.back().size_key, "the green stack would be " + number_text(h) +
                                                    " m high, less than one largest-particle diameter (" + number_text(d_big) +
                                                    " m, species \"" + big + "\")");
}

void warn_diameter(const TomlSection& t, const std::string& key, double d) {
  warn_range(t, key, d, 1e-8, 1e-3, "m", "10 nm – 1 mm", "powders (a size in µm typed as metres?)");
}

void warn_spread(const TomlSection& t, const Species& sp) {
  if (sp.distribution != SizeDistribution::Lognormal || !(sp.spread > 1.0) || sp.d_max > 0) return;
  t.warn("spread", "a lognormal spread of " + number_text(sp.spread) + " without d_max: E[D^3] is e^(4.5 spread^2) = " +
                       number_text(std::exp(4.5 * sp.spread * sp.spread)) +
                       " times the median's cube, so a few particles take most of the volume; cut the tail with d_max");
}

void warn_material(const TomlSection& t, const Material& m) {
  warn_range(t, "density", m.density, 100.0, 25000.0, "kg/m^3", "100 – 25000 kg/m^3", "solids");
  warn_range(t, "youngs_modulus", m.elastic.youngs_modulus, 1e6, 2e12, "Pa", "1 MPa – 2 TPa", "solids");
}

void warn_sintering(const TomlSection& s, const CaseSettings& cs) {
  const SinteringParams& sp = cs.sintering;
  warn_range(s, "temperature", sp.temperature, 300.0, 2500.0, "K", "300 – 2500 K", "furnaces (a temperature in °C?)");
  warn_range(s, "gamma_s", sp.gamma_s, 0.01, 10.0, "J/m^2", "0.01 – 10 J/m^2", "surface energies");
  if (sp.law != "bouvard-mcmeeking") return;
  double d = 0.0;
  for (const Layer& layer : cs.layers)
    for (const Species& x : layer.species)
      if (!fugitive(cs, x)) d = d > 0 ? std::min(d, smallest_diameter(x)) : smallest_diameter(x);
  const double year = 365.25 * 86400.0, tau = sp.tau(0.5 * d);
  if (d > 0 && tau > year)
    s.warn("dbD0b", "the time scale tau = " + number_text(tau) + " s at the smallest diameter (" + number_text(d) +
                        " m) is above a year: check the diameters (m), dbD0b, Qb and temperature");
}

}  // namespace sinter
