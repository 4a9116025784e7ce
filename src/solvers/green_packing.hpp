#pragma once
/// Green packing (docs/physics.md §3): random placement at low density, then uniaxial compaction of a
/// laterally periodic box by the top plane with stiff (adhesive) repulsion, to a target porosity.
#include <cstdint>
#include <string>
#include <vector>

#include "core/sample.hpp"
#include "models/materials.hpp"
#include "models/powder.hpp"
#include "core/process_group.hpp"
#include "solvers/packing_settings.hpp"

namespace sinter {

/// Figures of a packing run.
struct PackingReport {
  double porosity = 0.0;       ///< 1 − (non-fugitive volume) / (box volume)
  double residual = 0.0;       ///< max |net force| / (k R) at the end
  double max_overlap = 0.0;    ///< largest pair overlap h / R* at the end
  int sweeps = 0;
  long bonded_pairs = 0;
  long largest_part = 0;       ///< most particles one process held at once while relaxing (its own and ghosts)
  double seconds = 0.0;
};

/// Particle counts per species for a layer (largest-remainder rounding), given a total count
/// or a solid volume.
std::vector<long> species_counts(const Layer& layer, long n_total, double solid_volume);

/// Particle counts per layer and species that pack_stack will place (known before packing: a
/// layer given by its green thickness gets the count its solid volume implies).
std::vector<std::vector<long>> stack_counts(const std::vector<Layer>& layers, const MaterialTable& mats,
                                            const PackingSettings& set);

/// What the particles of a packing add up to, summed in id order as one process adds them, so that
/// the ranks of a distributed run, none of which holds the whole, use the serial values.
struct PackingSums {
  long particles = 0;        ///< all of them
  long kept = 0;             ///< those that are not pore formers (stay after remove_fugitive)
  double radius = 0.0;       ///< sum of the radii, m (mean radius: radius / particles)
  double kept_radius = 0.0;  ///< sum of the kept particles' radii, m
  double max_radius = 0.0;   ///< m
  double volume = 0.0;       ///< sum of the volumes, m^3 (Sample::solid_volume of the whole)
  std::vector<long> species_particles;  ///< per species index (counted over all layers in order)
  std::vector<double> species_volume;   ///< sum of the volumes per species index, m^3
  /// The kept particles' mean radius, m (0 when none is kept).
  double kept_mean_radius() const { return kept > 0 ? kept_radius / double(kept) : 0.0; }
};

/// Packs a stack of layers (the first at the bottom) into a new sample (periodic x/y, planes at z = 0
/// and z = top): random placement of each layer in its own band, then one affine compaction of the
/// whole stack, so every layer reaches set.porosity after pore-former removal. Pore formers are
/// placed wholly inside their layer's band. Particles carry their layer index and a species index
/// counted over all layers in order, and ids 0..N−1 in the order of the draws; the result is in id
/// order. On a group of several processes each process places (Placement::Tiled; with Sequential
/// every process places the whole) and relaxes its own particles, with copies of the others' within
/// reach, and every process returns the packing of one process, bit for bit (collective). `sums`:
/// what the packing's particles add up to.
Sample pack_stack(const std::vector<Layer>& layers, const MaterialTable& mats, const PackingSettings& set,
                  PackingReport* rep, const ProcessGroup& group = ProcessGroup(), PackingSums* sums = nullptr);

/// pack_stack without gathering the result (collective): each rank returns its own particles, in id
/// order (those of pack_stack's sample split over the ranks), and `sums` of the whole packing.
Sample pack_stack_part(const std::vector<Layer>& layers, const MaterialTable& mats, const PackingSettings& set,
                       PackingReport* rep, PackingSums* sums, const ProcessGroup& group);

/// Packs one layer; its size is layer.particles / layer.green_thickness, or else set.n_particles /
/// set.green_height.
Sample pack_layer(const Layer& layer, const MaterialTable& mats, const PackingSettings& set, PackingReport* rep,
                  const ProcessGroup& group = ProcessGroup());

/// Removes fugitive (pore-former) particles; returns how many were removed.
std::size_t remove_fugitive(Sample& s, const MaterialTable& mats);

}  // namespace sinter
