#pragma once
/// Settings of the green-packing stage (data only; the [packing] table of the case file). The
/// algorithm that reads them is in green_packing.hpp.
#include <cstdint>

#include "models/law_params.hpp"

namespace sinter {

/// How the random placement puts the particles in the box: one sequence over the whole box
/// (largest first), or tile by tile (docs/method.md "Green packing"), which spreads over processes
/// and gives the same packing on any number of them.
enum class Placement { Sequential, Tiled };

/// Settings of the packing stage.
struct PackingSettings {
  double lx = 0.0, ly = 0.0;       ///< lateral box size, m
  long n_particles = 0;            ///< total particle count (pore formers included), or 0 ...
  double green_height = 0.0;       ///< ... the green height (m) after compaction
  double porosity = 0.5;           ///< green porosity target, measured without fugitive particles
  std::uint64_t seed = 1;
  double initial_porosity = 0.8;   ///< porosity of the random placement
  int compaction_steps = 120;      ///< affine compaction increments
  int relax_iterations = 25;       ///< relaxation sweeps per increment
  int final_iterations = 2000;     ///< max sweeps after the last increment
  double tolerance = 1e-2;         ///< relaxed when max |net force| / (k R) is below this
  double momentum = 0.0;           ///< heavy-ball momentum of the relaxation (0 = plain Jacobi), < 1
  double pore_former_stiffness = 0.02; ///< compaction stiffness of fugitive particles relative to the powder's
  Placement placement = Placement::Sequential;
  long tile_particles = 512;       ///< particles per tile of the tiled placement (about; the tiles are at least a largest diameter wide)
  RepulsionParams law;
};

}  // namespace sinter
