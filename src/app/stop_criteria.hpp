#pragma once
/// When a stage stops: stop criteria as objects (a porosity by any of the run's measures, a
/// normalized time), each landing a snapshot, so that the sintering stage never names what it stops on.
#include <memory>
#include <string>
#include <vector>

#include "analysis/microstructure.hpp"
#include "core/sample.hpp"
#include "io/case_file.hpp"

namespace sinter {

/// Which porosity a run follows and its stops refer to: the whole sample's or one layer's, of the
/// union of the spheres (voxels, docs/physics.md §7) or of the particles' own volumes.
struct PorosityMeasure {
  int layer = -1;                 ///< layer index; −1: the whole sample
  bool particle_volumes = false;  ///< particle_volume_porosity instead of the voxel count
  std::string name;               ///< how the log names it ("porosity of layer anode (particle volumes)")
  /// The measure's value (1) in a measurement of every layer.
  double of(const LayeredPorosity& lp) const;
};

/// The case's measure: [sintering] stop_layer and stop_on_particle_volumes.
PorosityMeasure porosity_measure(const CaseSettings& cs);

/// What a stop criterion sees of a run after each step.
struct StopView {
  const Sample* sample = nullptr;  ///< the state in memory (criteria on other quantities read it)
  double tau = 0.0;                ///< normalized-time unit, s
  double porosity = 0.0;           ///< by the run's measure (1)
  double porosity_rate = 0.0;      ///< −d porosity/dt over the last step, 1/s
  double time() const { return sample->time; }
};

/// The densest state of a run so far (a porosity that rises again past it is at the end of what the
/// model describes).
struct DensestState {
  double porosity = 0.0;  ///< 1
  long step = 0;
  double time = 0.0;      ///< s
};

/// One stop of a stage: when it is reached, how far the next step may go without passing it, how far
/// the run has come, and whether it can still be reached.
class StopCriterion {
 public:
  virtual ~StopCriterion() = default;
  /// True once the run is at the stop (within its landing tolerance).
  virtual bool reached(const StopView& now) const = 0;
  /// The longest next step (s) that lands on the stop rather than past it; 0: no bound.
  virtual double step_cap(const StopView& now) const = 0;
  /// The fraction (1) of the way from `start` to this stop.
  virtual double progress(const StopView& start, const StopView& now) const = 0;
  /// Why the stop can no longer be reached ("(porosity 0.3) cannot be reached: …"), or "".
  virtual std::string unreachable(const StopView& now, const DensestState& densest) const {
    (void)now;
    (void)densest;
    return "";
  }
};

/// Stops when the run's porosity measure has come down to a target (landing within 1e-4).
class PorosityStop final : public StopCriterion {
 public:
  PorosityStop(double target, std::string measure_name) : target_(target), measure_(std::move(measure_name)) {}
  bool reached(const StopView& now) const override;
  double step_cap(const StopView& now) const override;
  double progress(const StopView& start, const StopView& now) const override;
  std::string unreachable(const StopView& now, const DensestState& densest) const override;

 private:
  double target_;        ///< 1
  std::string measure_;  ///< the measure's name, for the message
};

/// Stops at a normalized time t/τ.
class TimeStop final : public StopCriterion {
 public:
  explicit TimeStop(double t_over_tau) : t_(t_over_tau) {}
  bool reached(const StopView& now) const override;
  double step_cap(const StopView& now) const override;
  double progress(const StopView& start, const StopView& now) const override;

 private:
  double t_;  ///< 1
};

/// The sintering stops of a case, in order: [sintering] stops (porosities) or stop_times.
std::vector<std::unique_ptr<StopCriterion>> sintering_stops(const CaseSettings& cs, const PorosityMeasure& m);

}  // namespace sinter
