#pragma once
/// Checks of a case that need more than one key: the packing's composition and geometry (errors,
/// before any file is touched) and the plausibility of values (warnings), each naming its key.
#include <string>
#include <vector>

#include "io/case_file.hpp"
#include "io/toml_reader.hpp"

namespace sinter {

/// Where one layer's keys are in the case file.
struct LayerKeys {
  std::vector<TomlSection> species;  ///< its species' tables, in order
  TomlSection size;                  ///< the table holding its size key
  std::string size_key;              ///< particles, green_height, green_thickness or sintered_thickness
};

/// Every species of every layer gets at least one particle (the counts pack_stack will place);
/// otherwise InputError at the species' volume_fraction naming how many particles (or which green
/// thickness) the layer would need.
void check_composition(const CaseSettings& cs, const std::vector<LayerKeys>& keys);

/// The box is at least 3 largest diameters wide and the green stack at least one largest diameter
/// high (Species::largest_diameter); otherwise InputError at box.lateral_size or the size key.
void check_geometry(const CaseSettings& cs, const std::vector<LayerKeys>& keys, const TomlSection& box);

/// Warns for a diameter (m) outside 10 nm – 1 mm.
void warn_diameter(const TomlSection& t, const std::string& key, double d);

/// Warns for a lognormal spread above 1 without d_max (a few huge particles would hold the volume).
void warn_spread(const TomlSection& t, const Species& sp);

/// Warns for a density (kg/m^3) or Young's modulus (Pa) outside those of solids.
void warn_material(const TomlSection& t, const Material& m);

/// Warns for a temperature (K) outside 300–2500 K and a time scale τ above a year at the smallest
/// species' diameter.
void warn_sintering(const TomlSection& s, const CaseSettings& cs);

}  // namespace sinter
