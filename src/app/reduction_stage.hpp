#pragma once
/// Stage 4, reduction: a sintered state's reducing material (NiO) shrinks to its product (Ni) in
/// increments of volume loss, each an elastic equilibrium (docs/physics.md §6).
#include <chrono>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "app/reduction_history.hpp"
#include "app/stage.hpp"
#include "io/case_file.hpp"
#include "core/process_group.hpp"
#include "solvers/reduction.hpp"

namespace sinter {

class Progress;

/// Reads the sintered state a reduction starts from (collective): on several processes each rank
/// its part, made a share with the reducer's ghosts; throws InputError for a state not sintered.
void read_reduction_start(const std::filesystem::path& from, const ProcessGroup& group, RunState& st);

/// Reduction as a stage: a sintered state in (read_reduction_start of `from`), the reduced state
/// out. The runner's folder gets history.csv (one row per increment, row 0 = before reduction) and a
/// snapshot with its analysis at each record volume loss; the log a line per record and a summary.
class ReductionStage final : public Stage {
 public:
  /// from: the snapshot the state came from (named in labels; its green state is the shrinkage's
  /// reference); snapshot_materials: its materials, matched to the case's (InputError for one the
  /// case does not declare).
  ReductionStage(const CaseSettings& cs, const std::filesystem::path& from, const MaterialTable& snapshot_materials);
  ~ReductionStage() override;
  StageKind kind() const override { return StageKind::Reduction; }
  void run(RunState& st, Runner& runner) override;

 private:
  void enter(RunState& st, Runner& runner);
  MicrostructureReport measure(Runner& runner, double& seconds) const;
  Sample view() const;
  Vec3 spread() const;
  void history_row(Runner& runner, int increment, const IncrementRecord& rec, const MicrostructureReport& rep,
                   double t_analysis);
  IncrementRecord advance(const RunState& st, Runner& runner, double target);
  void record(const RunState& st, Runner& runner, const IncrementRecord& rec, const MicrostructureReport& rep);
  void finish(RunState& st, Runner& runner, std::size_t increments);

  const CaseSettings& cs_;
  std::string source_, green_;  ///< the start's file name; its green snapshot ("" if none)
  MaterialTable mats_;          ///< the snapshot's, with the case's elastic properties and the product
  int reducing_ = -1, product_ = -1;  ///< the reducing material's and the product's index in mats_
  ReductionSettings set_;
  std::unique_ptr<Reducer> red_;
  ProcessGroup over_;           ///< what whole-sample sums go over
  double column_ = 0.0, bottom0_ = 0.0;  ///< bottom surface's column width and height before, m
  Vec3 spread0_ = Vec3::Zero();          ///< centres' spread before, m
  ReductionFrame frame_;
  std::unique_ptr<Progress> bar_;
  int index_ = 0;               ///< snapshots written
  long newton_ = 0, factorizations_ = 0;
  std::chrono::steady_clock::time_point t_start_;
};

}  // namespace sinter
