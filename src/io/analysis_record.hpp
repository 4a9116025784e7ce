#pragma once
/// Records of a microstructure analysis: a JSON record per state, CSV tables beside it, a summary
/// table for the terminal, and the run-level CSV (one row per analysed snapshot). Schema: docs/analysis.md.
#include <string>
#include <vector>

#include "analysis/microstructure.hpp"
#include "analysis/section.hpp"
#include "io/voxel_io.hpp"
#include "models/materials.hpp"

namespace sinter {

/// What an analysis writes besides its record and tables.
struct AnalysisExports {
  bool image = false;                       ///< write the labelled voxel image
  double image_voxels_per_diameter = 20.0;  ///< voxels per smallest species' mean diameter
  VoxelFormats formats;                     ///< HDF5 and/or raw + .mhd
  bool level_set = false;                   ///< also store φ in the HDF5 image (4 bytes per voxel)
  bool image_whole_sample = false;          ///< image the bounding box of all particles, not the measuring region
  char section_axis = 'z';                  ///< normal of the section plane: x, y or z
  double section_position = 0.5;            ///< section plane, as a fraction of the sample extent along the axis
  bool figures = true;                      ///< PNG figures through tools/sinter_figures.py (python3-matplotlib)
};

/// Where a report comes from (copied into its record).
struct RecordSource {
  std::string snapshot;      ///< snapshot file name
  std::string stage, label;  ///< snapshot stage and label
  long step = 0;
  double time = 0.0;         ///< s
  double tau = 0.0;          ///< normalized-time unit, s (0 if unknown)
  std::string green;         ///< file the green reference came from ("" if none)
};

/// Writes STEM.analysis.json and the tables STEM.profile.csv, STEM.pairs.csv, STEM.coordination.csv,
/// STEM.percolation.csv (and STEM.layers.csv for layered samples) atomically; returns the paths.
/// image (may be null) adds the voxel image's own measurements to the record.
std::vector<std::string> write_analysis_record(const std::string& stem, const MicrostructureReport& rep,
                                               const MaterialTable& mats, const RecordSource& src,
                                               const VoxelImageSummary* image = nullptr);

/// Writes the disks of a section as CSV (u_m, v_m, r_m, material, coordination, id) with a header
/// comment naming the plane.
void write_section_csv(const std::string& path, const std::vector<SectionDisk>& disks, const MaterialTable& mats,
                       char axis, double position);

/// The JSON text of a record (what write_analysis_record puts in STEM.analysis.json).
std::string analysis_json(const MicrostructureReport& rep, const MaterialTable& mats, const RecordSource& src,
                          const VoxelImageSummary* image = nullptr);

/// A human-readable summary table of a report.
std::string summary_table(const MicrostructureReport& rep, const MaterialTable& mats);

/// Reads every *.analysis.json in `folder` (sorted by name) and writes them as one CSV table to
/// `csv_path` (one row per record); returns the number of rows.
int collect_series(const std::string& folder, const std::string& csv_path);

}  // namespace sinter
