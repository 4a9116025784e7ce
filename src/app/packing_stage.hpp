#pragma once
/// Stage 1, packing: the green state of the case's layers (periodic x/y), before pore-former removal.
#include <filesystem>
#include <string>

#include "app/stage.hpp"
#include "io/case_file.hpp"
#include "core/process_group.hpp"
#include "solvers/green_packing.hpp"

namespace sinter {

/// Green packing of the case's layers (periodic x/y), before pore-former removal, split over the
/// group's processes (collective), the result the serial one, in its spatial order (spatial_order):
/// the whole sample on every rank, or, with `share` on several processes, this rank's share of it
/// (Sample::share: its particles of that order, no ghosts; no rank holds the whole). `sums`: the
/// packing's (what green_meta and prepare_sintering need to compute as one process does on the whole).
Sample pack_stage(const CaseSettings& cs, std::string* summary, const ProcessGroup& group = ProcessGroup(),
                  PackingSums* sums = nullptr, bool share = false);

/// One log line per species of the packing ("\n  layer "L", species "S": N particles, volume
/// fraction A (requested R)"): its count and achieved share of its layer's solid volume.
std::string composition_lines(const CaseSettings& cs, const PackingSums& sums);

/// The metadata of a green snapshot, from the packing's sums.
SnapshotMeta green_meta(const Sample& s, const PackingSums& sums, const std::string& hash);

/// The packing as a stage: packs (pack_stage), logs its summary, writes the green snapshot `file`
/// and analyses it. The state in is ignored; the state out is the green one (no contacts, the case's
/// materials).
class PackingStage final : public Stage {
 public:
  /// share: end in shares on several processes; file: the green snapshot; standalone (`sinter
  /// pack`): the log names the snapshot written, instead of saying how a distributed state was made.
  PackingStage(bool share, std::filesystem::path file, bool standalone)
      : share_(share), file_(std::move(file)), standalone_(standalone) {}
  StageKind kind() const override { return StageKind::Packing; }
  void run(RunState& st, Runner& runner) override;

 private:
  bool share_;
  std::filesystem::path file_;
  bool standalone_;
};

}  // namespace sinter
