#pragma once
/// Stage 3, sintering: the state advanced by the case's stepper through its stops, each stop a
/// snapshot of the series.
#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "analysis/porosity.hpp"
#include "app/sintering_history.hpp"
#include "app/stage.hpp"
#include "app/stop_criteria.hpp"
#include "io/case_file.hpp"
#include "core/process_group.hpp"
#include "solvers/sintering_stepper.hpp"

namespace sinter {

class Progress;

/// The sintering laws of a case: the reference set plus its [[sintering.pairs]].
SinteringLaws make_sintering_laws(const CaseSettings& cs);

/// Creates the stepper the case asks for (implicit with its solver backend, or explicit); the
/// implicit one splits its systems over the group's processes.
std::unique_ptr<SinteringStepper> make_stepper(const CaseSettings& cs, const ProcessGroup& group = ProcessGroup());

/// Sintering as a stage: a burnt-out state (or one a former run stopped at) in, the state at the
/// last stop out. Each step's porosity is measured (the stops' measure, every layer's), each step is
/// a history row, each stop a snapshot with its analysis; checkpoints as the case says.
class SinteringStage final : public Stage {
 public:
  /// fresh: the state has just been burnt out (the history starts anew); share_ready: it is already
  /// a share of the distributed state (burn-out made it one).
  SinteringStage(const CaseSettings& cs, SinteringStepper& stepper, bool fresh, bool share_ready);
  ~SinteringStage() override;
  StageKind kind() const override { return StageKind::Sintering; }
  void run(RunState& st, Runner& runner) override;

 private:
  void enter(RunState& st, Runner& runner);
  double measure(const ProcessGroup& group);
  void history_row(Runner& runner, const StepRecord& rec);
  void land(RunState& st, Runner& runner, std::size_t k);
  StepRecord advance(RunState& st, Runner& runner, std::size_t k);
  void after_step(RunState& st, Runner& runner, std::size_t k, const StepRecord& rec);
  void checkpoint(RunState& st, Runner& runner, bool by_steps);
  StopView view() const { return {&st_->s, tau_, eps_, eps_rate_}; }

  const CaseSettings& cs_;
  SinteringStepper& stepper_;
  bool fresh_, share_ready_;
  RunState* st_ = nullptr;  ///< the state being sintered (during run)
  PorosityMeasure measure_;
  std::vector<std::unique_ptr<StopCriterion>> stops_;
  PorosityMeter meter_;
  double margin_ = 0.0, voxel_ = 0.0;  ///< measuring region's lateral margin and voxel edge, m
  double tau_ = 0.0;                   ///< s
  double eps_ = 0.0, eps_start_ = 0.0, eps_rate_ = 0.0;  ///< the measure now, at the start, its rate (1/s)
  DensestState densest_;
  long steps_here_ = 0;
  SinteringFrame frame_;
  std::unique_ptr<Progress> bar_;
  std::chrono::steady_clock::time_point t_start_;
};

}  // namespace sinter
