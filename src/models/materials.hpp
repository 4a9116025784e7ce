#pragma once
/// Materials as data: a name, the conduction phase it belongs to, and a density.
#include <string>
#include <vector>

#include "models/law_params.hpp"

namespace sinter {

/// Which conducting phase a material belongs to (used by TPB and percolation).
enum class Phase { Electronic, Ionic, Fugitive, Inert };

/// One material of a run (e.g. NiO, YSZ); never hard-wired by name in the physics.
struct Material {
  std::string name;
  Phase phase = Phase::Inert;
  double density = 6000.0;  ///< kg/m^3, used only for the explicit reference integrator's masses
  ElasticParams elastic;    ///< reduction stage: modulus, Poisson ratio and bond strength (docs/method.md)
};

/// The materials of a run; particles refer to them by index.
struct MaterialTable {
  std::vector<Material> items;
  int find(const std::string& name) const {
    for (std::size_t k = 0; k < items.size(); ++k)
      if (items[k].name == name) return int(k);
    return -1;
  }
  std::size_t size() const { return items.size(); }
};

const char* phase_name(Phase p);

}  // namespace sinter
