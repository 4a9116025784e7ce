#pragma once
/// Stage 2, burn-out: the green state becomes the state sintering starts from.
#include "app/stage.hpp"
#include "io/case_file.hpp"
#include "core/process_group.hpp"
#include "solvers/sintering_stepper.hpp"

namespace sinter {

/// Removes pore formers, replaces periodic x/y by free lateral surfaces (dropping contacts across
/// the former boundary), sets the top mode and finds the initial bonds. A share of a green state
/// (pack_stage with sums; collective, a stepper that splits the state) becomes the share of the
/// prepared whole, bit for bit: its particles go to their owners in the spatial order of the sample
/// without pore formers (cells of 2 × kept_mean_radius, the packing's exact mean radius of those),
/// which fetch their ghosts and find the initial bonds of their own particles.
void prepare_sintering(Sample& s, ContactNetwork& net, const CaseSettings& cs, SinteringStepper& stepper,
                       const ProcessGroup& group = ProcessGroup(), double kept_mean_radius = 0.0);

/// Burn-out as a stage: a green state in (prepare_sintering with the stepper that will sinter it), a
/// state at t = 0 of sintering out, its metadata that of a sintering state with no stop done.
class BurnOutStage final : public Stage {
 public:
  BurnOutStage(const CaseSettings& cs, SinteringStepper& stepper) : cs_(cs), stepper_(stepper) {}
  StageKind kind() const override { return StageKind::BurnOut; }
  void run(RunState& st, Runner& runner) override;

 private:
  const CaseSettings& cs_;
  SinteringStepper& stepper_;
};

}  // namespace sinter
