#pragma once
/// XDMF descriptions of the snapshots, so that ParaView reads their particles (points with radius,
/// material, id and layer) from the HDF5 files.
#include <cstddef>
#include <string>
#include <vector>

namespace sinter {

/// Writes the XDMF file for one snapshot (points with radius, material, id) next to it.
void write_snapshot_xdmf(const std::string& h5_path, std::size_t n_particles, double time);

/// Writes a temporal collection XDMF listing the given snapshots (paths relative to the file).
void write_collection_xdmf(const std::string& path, const std::vector<std::string>& h5_names,
                           const std::vector<std::size_t>& n_particles, const std::vector<double>& times);

}  // namespace sinter
