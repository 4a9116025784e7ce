#pragma once
/// The case file (case.toml), parsed once into typed, validated settings.
#include <string>
#include <vector>

#include "analysis/analysis_settings.hpp"
#include "io/analysis_record.hpp"
#include "models/materials.hpp"
#include "models/powder.hpp"
#include "models/law_params.hpp"
#include "solvers/packing_settings.hpp"
#include "solvers/reduction_settings.hpp"
#include "solvers/solver_options.hpp"
#include "solvers/step_settings.hpp"

namespace sinter {

/// Which integrator runs the sintering stage.
enum class SinteringMethod { Implicit, Explicit };

/// Settings of the explicit reference integrator (damped, mass-scaled).
struct ExplicitSettings {
  double mass_scaling = 1e21;   ///< factor on the physical particle masses
  double safety = 0.5;          ///< fraction of the stability limit used as time step
  double damping = 0.0;         ///< global viscous damping, 1/s relative to the mass (0 = none)
};

/// Sintering parameters of one material pair that differ from the reference set.
struct MaterialPairParams {
  int a = 0, b = 0;  ///< material indices (either order)
  SinteringParams p;
};

/// Everything a run needs, validated.
struct CaseSettings {
  std::string file;                 ///< path of case.toml
  std::string directory;            ///< case directory
  std::string name, description;
  std::uint64_t seed = 1;
  MaterialTable materials;
  std::vector<Layer> layers;         ///< the stack, bottom (electrolyte side) first
  PackingSettings packing;
  SinteringParams sintering;            ///< reference set: every pair not listed in pair_params, and τ (E5)
  std::vector<MaterialPairParams> pair_params;  ///< [[sintering.pairs]]
  StepControl control;
  TopMode top = TopMode::Plate;
  SinteringMethod method = SinteringMethod::Implicit;
  ExplicitSettings explicit_integrator;
  std::vector<double> stop_porosities;  ///< decreasing porosities at which to stop and write
  std::vector<double> stop_times;       ///< increasing normalized times t/τ at which to stop
  int stop_layer = -1;                  ///< stops are porosities of this layer (index), −1 = of the whole sample
  /// Which porosity the stops refer to: the union of the spheres (docs/physics.md §7, default) or the
  /// particles' own volumes (mass-conserving; particle_volume_porosity).
  bool stop_on_particle_volumes = false;
  long max_steps = 1000000;
  SolverOptions solver;
  AnalysisSettings analysis;            ///< how states are measured ([analysis])
  AnalysisExports exports;              ///< what each stop's analysis writes besides its record
  bool has_reduction = false;           ///< the case has a [reduction] table
  ReductionSettings reduction;          ///< [reduction]: NiO → Ni after sintering
  std::string output_directory;         ///< absolute or relative to the case directory
  int progress_every = 10;              ///< steps between progress lines on a non-terminal
  /// Sintering checkpoints (OUTPUT/checkpoint.h5, replaced atomically) every this many steps; the
  /// solver state is reset there as at stops, so a run resumed from one is bit-identical. 0 = none.
  int checkpoint_steps = 20;
  /// Also a checkpoint when this much wall time (min) passed since the last one; 0 = none. Such a
  /// checkpoint does not reset the solver (runs stay deterministic): resuming from it is exact to round-off.
  double checkpoint_minutes = 0.0;
  /// Plausibility warnings of the case file ("file:line: key 'k': warning: ..."), for stderr and the log.
  std::vector<std::string> warnings;
};

/// Reads and validates a case; `path` is a case directory (containing case.toml) or a file.
/// Throws InputError naming the file, line and key.
CaseSettings load_case(const std::string& path);

/// Hash of the case file's bytes (hex), stored in snapshots so a resume can check its input.
std::string case_hash(const std::string& file);

}  // namespace sinter
