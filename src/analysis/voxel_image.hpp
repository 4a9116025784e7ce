#pragma once
/// Labelled voxel images of a sphere packing (0 = pore, material index + 1 = solid), built one z layer
/// at a time so images larger than memory can be streamed to disk. Each voxel centre takes the label
/// of the sphere with the smallest power distance |x − c|² − R² (the radical-plane split of
/// overlapping spheres). Optionally the clipped level-set function φ = max_i (R_i − |x − c_i|)
/// (> 0 in solid, m) is produced too; its zero surface, triangulated by marching tetrahedra, gives a
/// sub-voxel estimate of the pore surface that converges as the voxel shrinks, which a surface
/// counted on the labels cannot do (docs/analysis.md).
#include <cstdint>
#include <vector>

#include "analysis/porosity.hpp"
#include "core/sample.hpp"
#include "models/materials.hpp"

namespace sinter {

/// Receives the image layer by layer (z from low to high; x fastest in each layer).
class VoxelLayerSink {
 public:
  virtual ~VoxelLayerSink() = default;
  /// labels has nx·ny entries; phi has nx·ny entries or is null when the level set is not requested.
  virtual void layer(int iz, const std::uint8_t* labels, const float* phi) = 0;
};

/// Grid of a voxel image: cubic voxels of edge `voxel` from `origin`, nx × ny × nz of them.
struct VoxelGrid {
  Vec3 origin = Vec3::Zero();
  double voxel = 0.0;  ///< m
  int nx = 0, ny = 0, nz = 0;
  double volume() const { return double(nx) * ny * nz * voxel * voxel * voxel; }
};

/// What the builder measured while producing the image.
struct VoxelImageSummary {
  VoxelGrid grid;
  double porosity = 0.0;            ///< fraction of label-0 voxels
  std::vector<double> label_fraction;  ///< fraction of voxels with each label (index = label)
  double surface_levelset = 0.0;    ///< marching-tetrahedra area of φ = 0 per image volume, m^-1 (0 if φ off)
  double surface_faces = 0.0;       ///< (2/3)·(pore–solid voxel faces)·voxel² per image volume, m^-1
};

/// The grid of cubic voxels of edge `voxel` covering region r (rounded to whole voxels).
VoxelGrid voxel_grid(const Region& r, double voxel);

/// Builds the image of s on grid g. Fugitive particles are pore. Labels above 255 are refused.
/// With level_set true, φ is computed (clipped to ±2 voxels) and the surface estimate is made.
VoxelImageSummary build_voxel_image(const Sample& s, const MaterialTable& mats, const VoxelGrid& g, bool level_set,
                                    VoxelLayerSink* sink);

/// Area of the zero level set of a field sampled on two consecutive z layers (nx × ny each, spacing h),
/// summed over the cubes between them, by marching tetrahedra (6 tetrahedra per cube).
double levelset_area_between(const float* lower, const float* upper, int nx, int ny, double h);

}  // namespace sinter
