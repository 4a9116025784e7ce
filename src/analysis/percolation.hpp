#pragma once
/// Percolation of the conducting phases: clusters of same-phase particles joined by bonds, and which
/// of them connect the bottom (electrolyte side) to the top (current-collector side).
#include <vector>

#include "analysis/bonds.hpp"
#include "models/materials.hpp"

namespace sinter {

/// Clusters of same-phase particles (union–find over the bonds whose two particles share a phase).
struct PhaseClusters {
  std::vector<int> cluster;        ///< cluster id of each particle (−1 for skipped particles)
  std::vector<char> reaches_bottom, reaches_top;  ///< per cluster id
  int count = 0;                   ///< number of clusters
};

/// Per-particle flags saying whether a particle touches the bottom plane / the top of the sample.
struct BoundaryContact {
  std::vector<char> bottom, top;
};

/// Finds the clusters. phase_of[i] is the phase of particle i; skip[i] leaves a particle out.
PhaseClusters find_clusters(std::size_t n, const std::vector<Phase>& phase_of, const std::vector<Bond>& bonds,
                            const BoundaryContact& touch, const std::vector<bool>& skip = {});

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

}  // namespace sinter
