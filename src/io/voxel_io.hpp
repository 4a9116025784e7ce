#pragma once
/// Writers of labelled voxel images: HDF5 (with an XDMF file for ParaView) and raw bytes with a
/// MetaImage (.mhd) header, for PoreSpy, TauFactor, DREAM.3D, ITK and Fiji. Layout: docs/analysis.md.
#include <cstdio>
#include <memory>
#include <string>

#include "analysis/voxel_image.hpp"
#include "models/materials.hpp"

namespace sinter {

/// Which files a voxel export writes.
struct VoxelFormats {
  bool hdf5 = true;  ///< STEM.h5 (+ STEM.xdmf)
  bool raw = true;   ///< STEM.raw + STEM.mhd
};

/// Streams an image to disk layer by layer; files appear (atomically renamed) on finish().
class VoxelImageWriter : public VoxelLayerSink {
 public:
  /// stem: path without extension. level_set: also store φ (float32, m) as dataset /phi.
  VoxelImageWriter(const std::string& stem, const VoxelGrid& g, const MaterialTable& mats, VoxelFormats formats,
                   bool level_set);
  ~VoxelImageWriter() override;
  void layer(int iz, const std::uint8_t* labels, const float* phi) override;
  /// Writes the summary attributes, closes and renames the files.
  void finish(const VoxelImageSummary& summary);
  /// Paths written (valid after finish).
  std::vector<std::string> files() const;

 private:
  struct H5State;
  std::string stem_;
  VoxelGrid g_;
  MaterialTable mats_;
  VoxelFormats formats_;
  bool level_set_;
  std::unique_ptr<H5State> h5_;
  std::FILE* raw_ = nullptr;
  bool finished_ = false;
};

}  // namespace sinter
