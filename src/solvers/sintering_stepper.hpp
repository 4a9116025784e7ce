#pragma once
/// The interface shared by the implicit (default) and explicit (reference) sintering steppers.
#include <string>

#include "core/error.hpp"
#include "solvers/fault_seam.hpp"
#include "solvers/state_check.hpp"
#include "solvers/step_control.hpp"

namespace sinter {

/// Advances a sample and its contact network by one (macro) step of sintering.
class SinteringStepper {
 public:
  virtual ~SinteringStepper() = default;
  /// Adds contacts whose surfaces touch now; returns how many.
  virtual int update_contacts(const Sample& s, ContactNetwork& net) = 0;
  /// One step, bounded by dt_cap (s, 0 = none).
  virtual StepRecord step(Sample& s, ContactNetwork& net, double dt_cap) = 0;
  /// Time-step controller state (restart data).
  virtual double dt_next() const = 0;
  virtual void set_dt_next(double dt) = 0;
  /// True when the stepper works on each rank's share of a distributed state (Sample::share).
  virtual bool splits_state() const { return false; }
  /// The halo (m) of the ghosts a share of s needs (a stepper that splits the state).
  virtual double ghost_halo(const Sample& s) const {
    (void)s;
    return 0.0;
  }
  /// Drops reused solver state so that a resumed run continues exactly like an uninterrupted one.
  virtual void reset_solver_state() {}
  /// Plugs a test's fault injector into the stepper's seam (solvers/fault_seam.hpp); a stepper
  /// without the seam's points refuses an armed one.
  virtual void set_faults(FaultSeam faults) {
    SINTER_VERIFY(!faults.armed(), InputError, describe() << " has no fault-injection hook");
  }
  virtual std::string describe() const = 0;
  /// One line on where the linear solver's time went (for the log); empty if nothing to say.
  virtual std::string solver_summary() const { return {}; }
};

}  // namespace sinter
