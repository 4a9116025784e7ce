#pragma once
/// HDF5 snapshots (complete restart points) and their XDMF companions for ParaView.
/// Layout: docs/snapshot-format.md. Written by io/snapshot_write.cpp, read by io/snapshot_read.cpp.
#include <string>
#include <vector>

#include "assembly/contact_network.hpp"
#include "core/sample.hpp"
#include "models/materials.hpp"
#include "core/process_group.hpp"
// The snapshots' companions, for the callers that write a run's folder.
#include "io/durable_file.hpp"
#include "io/xdmf.hpp"

namespace sinter {

/// Metadata stored with a snapshot (root attributes).
struct SnapshotMeta {
  std::string stage = "green";  ///< "green" (packed, before sintering) or "sintering"
  std::string label;            ///< e.g. "stop 2 (porosity 0.40)"
  std::string case_hash;        ///< hash of the case file that produced it
  int stops_done = 0;           ///< sintering stops completed when written
  double dt_next = 0.0;         ///< s, time-step controller state
  double porosity = 0.0;        ///< measured porosity when written
  double tau = 0.0;             ///< normalized-time unit of the run, s
  double eps_rate = 0.0;        ///< last d(porosity)/dt, 1/s (stop landing state)
  /// A green state's mean radius (m) of its particles without pore formers, as the packing added
  /// them (in id order; 0: unknown): what numbers a distributed run's shares as one process numbers
  /// the whole (prepare_sintering).
  double kept_mean_radius = 0.0;
};

/// Writes s, its contacts and meta to path atomically (path.tmp, then rename). On a group of several
/// processes (each holding the whole state) the file is written collectively with parallel HDF5, each
/// process writing its own particles and a share of the contacts; the file is the same as a serial
/// run's (collective: every process calls; a failure anywhere throws IoError everywhere).
void write_snapshot(const std::string& path, const Sample& s, const ContactNetwork& net,
                    const MaterialTable& mats, const SnapshotMeta& meta, const ProcessGroup& group = ProcessGroup());

/// Reads a snapshot; throws InputError (not a snapshot, wrong version, missing data) or IoError.
void read_snapshot(const std::string& path, Sample& s, ContactNetwork& net, MaterialTable& mats,
                   SnapshotMeta& meta);

/// Reads one rank's part of a snapshot for a distributed run, no rank reading the whole (collective):
/// `owned`, the particles of the rows group.owned_particles(N) as a share (Sample::share) without
/// ghosts, with the whole sample's mean and largest radius; `ends`, the contacts with an end among
/// them, in the file's order, with i and j the ends' rows in the file (j = −1 for the planes, i < j
/// for a pair). partition.hpp's complete_share makes the share whole. A bad file throws InputError
/// on every rank, the one that found the fault naming it.
void read_snapshot_part(const std::string& path, const ProcessGroup& group, Sample& owned, ContactNetwork& ends,
                        MaterialTable& mats, SnapshotMeta& meta);

/// Reads only what a listing needs: particle count and physical time (s); and the stage ("green",
/// "sintering", "reduction") and whether the box is periodic when asked for.
void read_snapshot_header(const std::string& path, std::size_t& n_particles, double& time,
                          std::string* stage = nullptr, bool* periodic = nullptr);

/// True for the file names a run gives its snapshots ("NNN_label.h5", one dot), not for the
/// voxel images ("NNN_label.labels.h5") or temporary files written beside them.
bool is_snapshot_name(const std::string& filename);

}  // namespace sinter
