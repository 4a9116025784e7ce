#pragma once
/// The implicit quasi-static sintering stepper: each step solves force equilibrium K V = F (E7)
/// for the particle and plate velocities, then advances the geometry (Euler or midpoint).
#include <Eigen/Core>
#include <memory>
#include <string>

#include "assembly/contact_assembly.hpp"
#include "assembly/contact_detection.hpp"
#include "assembly/null_space.hpp"
#include "models/sintering_law.hpp"
#include "parallel/partition.hpp"
#include "solvers/linear_solver.hpp"
#include "solvers/sintering_stepper.hpp"
#include "solvers/state_check.hpp"

namespace sinter {

/// Advances a sample and its contact network in time by equilibrium solves.
class QuasiStaticSinterer final : public SinteringStepper {
 public:
  /// group: the processes the equilibrium systems are split over (default: this one alone); the
  /// solver must work on the same group (make_linear_solver). Every rank calls every member alike
  /// and assembles its own rows. Each holds either the whole sample and network (all ranks then
  /// advance the same state) or its share of them (Sample::share, parallel/partition.hpp: its own
  /// particles, their ghosts and contacts; the velocities are local, the ghosts move as their
  /// owners move them, and the ghosts are fetched anew when particles have moved far enough).
  QuasiStaticSinterer(const SinteringLaws& laws, const StepControl& ctl, std::unique_ptr<LinearSolver> solver,
                      const ProcessGroup& group = ProcessGroup());
  /// Adds contacts that touch now (used at start and after every step).
  int update_contacts(const Sample& s, ContactNetwork& net) override;
  /// One step; dt_cap (s, 0 = none) bounds the step (used to land on a stop).
  StepRecord step(Sample& s, ContactNetwork& net, double dt_cap = 0.0) override;
  /// The halo (m) of the ghosts a share needs: the contact and pattern reach plus a margin of one
  /// largest radius, half of which the particles may move before the ghosts are fetched anew.
  double ghost_halo(const Sample& s) const override;
  bool splits_state() const override { return true; }
  /// Solves the equilibrium velocities at the current state (no motion); returns the report.
  /// V: 3 per particle of s (a share's local particles), then 3 for the plate.
  StepRecord solve_velocities(const Sample& s, const ContactNetwork& net, Eigen::VectorXd& V) {
    return solve_at(s, net, net.a2, V, 0.0);
  }
  /// As solve_velocities, with bond radii squared a2 (m²) in place of net.a2; dt_bond > 0 averages
  /// the viscosities over a step of that length (local-exact bond integration).
  StepRecord solve_at(const Sample& s, const ContactNetwork& net, const std::vector<double>& a2,
                      Eigen::VectorXd& V, double dt_bond);
  /// Step size proposed for the next step (s); part of the restart state.
  double dt_next() const override { return dt_next_; }
  void set_dt_next(double dt) override { dt_next_ = dt; }
  const NullSpaceInfo& null_space() const { return ns_; }
  const ContactAssembler& assembler() const { return asm_; }
  /// Velocities of the last solve (3 per particle, then 3 for the plate), m/s.
  const Eigen::VectorXd& velocities() const { return V_; }
  LinearSolver& solver() { return *solver_; }
  const ProcessGroup& group() const { return group_; }
  /// Ghost fetches of a share so far (refresh_ghosts).
  long ghost_refreshes() const { return ghost_refreshes_; }
  /// Forget reused factorizations (so a resumed run sees the same solver state as an uninterrupted one),
  /// and free the preconditioner and K until the next step (the analysis at a stop then has their memory).
  void reset_solver_state() override {
    solver_->invalidate();
    solver_->release();
    asm_.release();  // the pattern (with its near pairs) is rebuilt from this state, as after a restart
    V_.resize(0);       // zero initial guess, as after a restart
  }
  void set_faults(FaultSeam faults) override { faults_ = std::move(faults); }
  std::string describe() const override { return "implicit quasi-static, " + solver_->name(); }
  std::string solver_summary() const override;

 private:
  /// Calls solve(dt) (which fills V) and shrinks dt until the a-posteriori error ratio of V at the
  /// start state s is <= 1 or max_retries is spent; returns the accepted dt.
  template <class Solve>
  double solve_with_retries(const Sample& s, const ContactNetwork& net, double dt, const Eigen::VectorXd& V,
                            StepRecord& rec, double& ratio, Solve&& solve);
  /// A share: fetches the ghosts anew (collective) when some particle moved more than half the
  /// halo's margin since the last fetch; V_ is renumbered with them.
  void refresh_ghosts_if_moved(Sample& s, ContactNetwork& net);
  /// The group a check or a step-control limit of s runs over: group_ for a share, else none.
  ProcessGroup state_group(const Sample& s) const { return share_group(s, group_); }
  /// Assembles K and F for bond radii squared a2 (m²) over a step dt_bond (s) with the run's law,
  /// handles the null space and checks that every particle is held; returns the largest sintering
  /// force (N, over the group).
  double assemble_system(const Sample& s, const ContactNetwork& net, const std::vector<double>& a2, double dt_bond,
                         StepRecord& rec);
  /// Checks the force equilibrium of the unpinned system for velocities V (throws NumericalFault).
  void check_equilibrium(const Sample& s, const Eigen::VectorXd& V, double fmax, const SolveReport& sr,
                         StepRecord& rec);
  /// The step proper (step() adds the clean-up after a fault).
  StepRecord advance(Sample& s, ContactNetwork& net, double dt_cap);
  /// Moves s by dt·V, updates bonds, clock and the next step proposal; checks the new state and
  /// leaves s as it was when the check fails.
  StepRecord finish_step(Sample& s, ContactNetwork& net, const Eigen::VectorXd& V, double dt, double ratio,
                         StepRecord& rec);
  SinteringLaws law_;
  StepControl ctl_;
  ProcessGroup group_;
  std::unique_ptr<LinearSolver> solver_;
  ContactAssembler asm_;
  ContactDetector det_;
  NullSpaceInfo ns_;
  Eigen::VectorXd F_, F_unpinned_, V_, V_half_, r_, xyz_;
  Eigen::VectorXd Vown_;          // a share: the solver's velocities, the rows of K held here
  Eigen::VectorXd xo_, yo_;       // a share: V on the operator's local numbering, and K V (residual check)
  GhostExchange ghosts_;          // a share: the ghosts' velocities from their owners
  std::vector<Vec3> x_fetched_;   // a share: the owned positions at the last ghost fetch
  bool fetched_ = false;          // a share: x_fetched_ holds the positions of a fetch
  long ghost_refreshes_ = 0;
  int label_rounds_max_ = 0;  // a share: the most rounds the null space's label agreement took
  SavedEntries pinned_entries_;  // K's entries replaced by the pinning, with their unpinned values
  Sample half_;
  std::vector<double> a2_half_, h_half_, a2_new_, h_new_;
  std::vector<Vec3> x_before_;  // positions before the move, restored when the new state fails a check
  double dt_next_ = 0.0;
  FaultSeam faults_;
};

}  // namespace sinter
