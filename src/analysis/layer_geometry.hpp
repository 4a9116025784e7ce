#pragma once
/// Where a sample's surfaces and layer interfaces lie, and the porosity of each layer of a stacked
/// sample (docs/physics.md §7; docs/analysis.md): the geometry that the microstructure analysis and the
/// layer targets of a sintering run measure.
#include <vector>

#include "analysis/porosity.hpp"
#include "core/process_group.hpp"
#include "core/sample.hpp"

namespace sinter {

/// Porosity of a region and of each layer of a stacked sample, on one voxel grid.
struct LayeredPorosity {
  double total = 0.0;              ///< porosity of the whole region
  std::vector<double> layer;       ///< porosity of each layer's z-range (one entry per layer)
  double total_volumes = 0.0;      ///< the same from the particles' volumes (particle_volume_porosity)
  std::vector<double> layer_volumes;  ///< each layer's, from the particles' volumes
  std::vector<double> interfaces;  ///< interface heights (layers − 1 entries), m
  std::vector<double> z_bounds;    ///< each layer's z-range in the region: layer l is [z_bounds[l], z_bounds[l+1]), m
};

/// Measures LayeredPorosity with voxels of edge ~ voxel (m) (and from the particles' volumes, in the
/// same regions); n_layers = number of layers of the case.
/// Each layer is measured between its interfaces and, laterally, inside the bounding box of its own
/// particles shrunk by lateral_margin (m) (layers shrink laterally at their own rates); a periodic
/// sample uses the whole box laterally.
LayeredPorosity layered_porosity(const Sample& s, const Region& r, double voxel, int n_layers, double lateral_margin,
                                 PorosityMeter& meter, const std::vector<bool>& skip = {});

/// Mean height of the top surface: the highest particle surface in each lateral column of one mean
/// diameter, averaged over the columns that hold particles (m). The height of a free-top sample; a
/// single high particle moves it by 1/columns only.
/// For a share of a distributed sample (Sample::share), the whole sample's, over the group (collective).
double column_top_height(const Sample& s, const std::vector<bool>& skip, double column,
                         const ProcessGroup& group = ProcessGroup());

/// Mean height of the bottom surface: the lowest particle surface in each lateral column, averaged
/// over the columns (m); the counterpart of column_top_height for a sample free at the bottom.
double column_bottom_height(const Sample& s, const std::vector<bool>& skip, double column,
                            const ProcessGroup& group = ProcessGroup());

/// Interface heights between consecutive layers: for layers k and k+1, the z that minimizes the number of
/// layer-k particle centres above it plus layer-(k+1) centres below it (midpoint of the best interval).
/// A share's interfaces (Sample::share) are those of the whole sample (collective then).
std::vector<double> layer_interfaces(const Sample& s, const std::vector<bool>& skip,
                                     const ProcessGroup& group = ProcessGroup());

}  // namespace sinter
