#pragma once
/// Percolation of the conducting phases: clusters of same-phase particles joined by bonds, and which
/// of them connect the bottom (electrolyte side) to the top (current-collector side).
#include <vector>

#include "analysis/bonds.hpp"
#include "models/materials.hpp"
#include "core/process_group.hpp"

namespace sinter {

/// Clusters of same-phase particles (union–find over the bonds whose two particles share a phase).
struct PhaseClusters {
  std::vector<int> cluster;        ///< cluster id of each particle (−1 for skipped particles)
  std::vector<char> reaches_bottom, reaches_top;  ///< per cluster id
  int count = 0;                   ///< number of clusters
  // A share's clusters (find_clusters on a group), per local cluster: its label (the smallest global
  // particle node in it), and the whole cluster's particles, volume (m^3) and phase.
  std::vector<long> label;
  std::vector<long> size;
  std::vector<double> volume;
  std::vector<Phase> phase;
};

/// Per-particle flags saying whether a particle touches the bottom plane / the top of the sample.
struct BoundaryContact {
  std::vector<char> bottom, top;
};

/// Finds the clusters. phase_of[i] is the phase of particle i; skip[i] leaves a particle out.
PhaseClusters find_clusters(std::size_t n, const std::vector<Phase>& phase_of, const std::vector<Bond>& bonds,
                            const BoundaryContact& touch, const std::vector<bool>& skip = {});

/// find_clusters for a share of a distributed sample (Sample::share; collective): the bonds and flags
/// of the share's particles (the flags of its own particles count), clusters joined across the ranks
/// by their smallest global node; cluster ids for every local particle, ghosts included, with the
/// whole clusters' flags.
PhaseClusters find_clusters(const Sample& s, const std::vector<Phase>& phase_of, const std::vector<Bond>& bonds,
                            const BoundaryContact& touch, const std::vector<bool>& skip, const ProcessGroup& group);

/// Percolation figures of one phase.
struct PhasePercolation {
  Phase phase = Phase::Inert;
  long particles = 0;              ///< particles of this phase
  double volume = 0.0;             ///< their summed sphere volume, m^3
  long clusters = 0;               ///< clusters (an isolated particle is a cluster of one)
  long largest_cluster = 0;        ///< particles in the largest cluster (by volume)
  double largest_fraction = 0.0;   ///< volume fraction of the phase in its largest cluster
  double spanning_fraction = 0.0;  ///< volume fraction of the phase in clusters touching bottom and top
  double bottom_fraction = 0.0;    ///< … in clusters touching the bottom
  double top_fraction = 0.0;       ///< … in clusters touching the top
  long spanning_clusters = 0;
};

/// Percolation figures of `phase` given the clusters.
PhasePercolation phase_percolation(Phase phase, const std::vector<Phase>& phase_of, const std::vector<double>& radius,
                                   const PhaseClusters& pc, const std::vector<bool>& skip = {});

/// Percolation figures of `phase` for the clusters of a share (find_clusters on a group; collective):
/// each cluster counted by the rank that owns its label.
PhasePercolation phase_percolation(Phase phase, const Sample& s, const PhaseClusters& pc, const ProcessGroup& group);

}  // namespace sinter
