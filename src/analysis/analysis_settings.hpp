#pragma once
/// How a state is measured: the settings of the microstructure analysis (docs/analysis.md), kept
/// apart from the analysis so that the case file reads them without the algorithms.

namespace sinter {

/// Settings of a microstructure analysis ([analysis] in the case file, or command-line flags).
struct AnalysisSettings {
  double lateral_margin = 2.0;       ///< measuring-region margin from free surfaces, largest-particle diameters
  double voxels_per_diameter = 10.0; ///< porosity grid: voxels per mean particle diameter
  double slab_thickness = 0.0;       ///< z-profile slab thickness, m; 0 = the smallest species' mean diameter
  double plane_distance = 0.1;       ///< a particle within this many mean diameters of the bottom plane (or
                                     ///< the top plate) touches it, for percolation
  double free_top_depth = 1.0;       ///< with a free top: particles within this many mean diameters of the
                                     ///< highest particle surface touch the top
};

}  // namespace sinter
