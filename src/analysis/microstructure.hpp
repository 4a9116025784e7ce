#pragma once
/// Microstructure characterization of a state (docs/physics.md §7, E8–E11): porosity and its z-profile, pore
/// surface, TPB length (total, per material pair, active), contacts, percolation, sample size.
/// Definitions, conventions and the record layout: docs/analysis.md.
#include <optional>
#include <vector>

#include "analysis/analysis_settings.hpp"
#include "analysis/layer_geometry.hpp"
#include "analysis/percolation.hpp"
#include "analysis/porosity.hpp"
#include "assembly/contact_network.hpp"
#include "core/sample.hpp"
#include "models/materials.hpp"

namespace sinter {

/// Size of the sample and porosity of the green state, the reference of shrinkage and of E11.
struct GreenReference {
  double height = 0.0, extent_x = 0.0, extent_y = 0.0;  ///< m
  double column_height = 0.0;  ///< mean top surface (see sample_height), m: the reference of free-top states
  double porosity = 0.0;                                ///< measured like the analysed state's
};

/// Contacts between two materials (a ≤ b, material indices) in the measuring region.
struct MaterialPairStats {
  int a = 0, b = 0;
  long contacts = 0;
  double mean_bond_radius = 0.0, std_bond_radius = 0.0;  ///< m
  double mean_a_over_r = 0.0;   ///< bond radius over the smaller particle radius
  bool electronic_ionic = false;
  double tpb_density = 0.0;     ///< TPB length per volume (E9 normalization), m^-2; electronic–ionic pairs only
};

/// Porosity in one z slab of the measuring region.
struct SlabPorosity {
  double z_lo = 0.0, z_hi = 0.0, porosity = 0.0;
  int layer = 0;  ///< layer that holds the slab's mid-height (0 for a single-layer sample)
};

/// Porosity of one layer of a stacked sample (z-range from the particles' layer labels).
struct LayerPorosity {
  int layer = 0;
  double z_lo = 0.0, z_hi = 0.0, porosity = 0.0;
  long particles = 0;
};

/// Everything the analysis measures on one state. Lengths in m, densities per m^3 of sample.
struct MicrostructureReport {
  // Sample.
  long particles = 0;             ///< analysed particles (pore formers excluded)
  long particles_in_region = 0;   ///< of which have their centre in the measuring region
  Region region;                  ///< measuring region
  double height = 0.0, extent_x = 0.0, extent_y = 0.0;  ///< sample size: top (plate, or column_top_height when free), bounding box
  std::optional<GreenReference> green;
  double shrink_z = 0.0, shrink_x = 0.0, shrink_y = 0.0;  ///< 1 − size / green size (when green is known)
  double mean_diameter = 0.0, sauter_diameter = 0.0, small_diameter = 0.0;  ///< m

  // Porosity (voxel-centre union, E-§7).
  double voxel = 0.0;             ///< voxel edge of the porosity grid (x, y), m
  double porosity = 0.0;
  double porosity_error = 0.0;    ///< |ε(h) − ε(2h)| / 3: Richardson estimate of the grid error for O(h²)
  std::vector<SlabPorosity> profile;
  std::vector<LayerPorosity> layers;  ///< filled when the sample has more than one layer

  // Pore surface (E9) and its bound (E10).
  double pore_surface = 0.0;      ///< m^-1
  double pore_surface_bound = 0.0;  ///< 6(1 − ε)/d32, m^-1 (= 6(1 − ε)/2R for a monomodal powder)

  // TPB (docs/physics.md §7, E11).
  double tpb_total = 0.0, tpb_active = 0.0;  ///< m^-2
  double electronic_fraction = 0.0;  ///< Φ: electronic share of the electronic + ionic solid volume
  double e11_coordination = 0.0;     ///< E11 with the measured Z and ε₀ (NaN without green reference)
  double e11_thickness = 0.0;        ///< E11 simple form, Z = 6 and t/t₀ (NaN without green reference)
  std::vector<MaterialPairStats> pairs;

  // Contacts.
  long pair_contacts = 0, plane_contacts = 0;  ///< in the region (contact point inside)
  double mean_coordination = 0.0;      ///< over particles in the region
  double mean_coordination_all = 0.0;  ///< over all particles (surface particles included)
  std::vector<long> coordination_histogram;  ///< [k] = particles in the region with k pair contacts
  double mean_bond_radius = 0.0, std_bond_radius = 0.0, mean_a_over_r = 0.0, std_a_over_r = 0.0;

  // Percolation, one entry per phase present (electronic, ionic, inert).
  std::vector<PhasePercolation> percolation;
};

/// Analyses a state. Pore formers (fugitive materials) count as pore. green may be null. On a group of
/// several processes (each holding the whole state) the work is split over them and every rank gets
/// the report: counts equal the serial ones exactly, sums to rounding (collective).
MicrostructureReport analyze_microstructure(const Sample& s, const ContactNetwork& net, const MaterialTable& mats,
                                            const AnalysisSettings& set, const GreenReference* green = nullptr,
                                            const ProcessGroup& group = ProcessGroup());

/// Measures the green reference (size and porosity) of a green state (collective on a group). The
/// state may be a share of a distributed sample, also one without ghosts (read_snapshot_part): the
/// whole sample's reference.
GreenReference green_reference(const Sample& green, const MaterialTable& mats, const AnalysisSettings& set,
                               const ProcessGroup& group = ProcessGroup());

/// E8: porosity after reduction if the sample did not shrink: ε_i + ΔV (1 − ε_i) Φ_NiO.
double e8_porosity(double eps_i, double delta_v, double phi_nio);

/// E11 with coordination Z, mean radius R (m), porosities ε and ε₀: 3(1−ε) Z Φ(1−Φ)/R² √(1 − ((1−ε₀)/(1−ε))^⅓).
double e11_coordination_form(double eps, double eps0, double z, double phi, double r);

/// E11 simple form: 72 (1−ε)/d² Φ(1−Φ) √(1 − t/t₀), d the diameter (m).
double e11_thickness_form(double eps, double thickness_ratio, double phi, double d);

}  // namespace sinter
