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
#include "solvers/linear_solver.hpp"

namespace sinter {

/// Time-integration scheme of the quasi-static stepper.
enum class Integrator { Euler, Midpoint };

/// Step-size control: accuracy limits on the change of geometry per step (no stability limit).
struct StepControl {
  Integrator integrator = Integrator::Midpoint;
  double max_dh = 0.05;         ///< max |Δh| per step relative to max(|h|, h_floor·R*)
  double h_floor = 1e-3;        ///< floor of the indentation scale, relative to R*
  double max_displacement = 0.02;  ///< max particle displacement per step relative to the mean radius
  double growth = 2.0;          ///< max ratio dt_new / dt_old
  double dt_max = 0.0;          ///< s; 0 = no limit
  double fixed_dt = 0.0;        ///< s; > 0 disables adaptivity (time-step convergence studies)
  double equilibrium_tol = 1e-6;  ///< max force residual relative to the largest sintering force
  InitialBond initial_bond = InitialBond::Coble;
};

/// Per-step figures for the history.
struct StepRecord {
  double dt = 0.0;
  int iterations = 0;            ///< linear-solver iterations, all solves of the step
  int factorizations = 0;
  double residual = 0.0;         ///< max force residual / max sintering force, last solve
  double t_contacts = 0.0, t_assembly = 0.0, t_solve = 0.0;  ///< wall seconds
  int new_contacts = 0;
  int isolated = 0, floating = 0;
};

/// Advances a sample and its contact network in time by equilibrium solves.
class QuasiStaticSinterer {
 public:
  QuasiStaticSinterer(const SinteringLaw& law, const StepControl& ctl, std::unique_ptr<LinearSolver> solver);
  /// Adds contacts that touch now (used at start and after every step).
  int update_contacts(const Sample& s, ContactNetwork& net);
  /// One step; dt_cap (s, 0 = none) bounds the step (used to land on a stop).
  StepRecord step(Sample& s, ContactNetwork& net, double dt_cap = 0.0);
  /// Solves the equilibrium velocities at the current state (no motion); returns the report.
  StepRecord solve_velocities(const Sample& s, const ContactNetwork& net, Eigen::VectorXd& V) {
    return solve_at(s, net, net.a2, V);
  }
  /// As solve_velocities, with bond radii squared a2 (m²) in place of net.a2.
  StepRecord solve_at(const Sample& s, const ContactNetwork& net, const std::vector<double>& a2,
                      Eigen::VectorXd& V);
  /// Step size proposed for the next step (s); part of the restart state.
  double dt_next() const { return dt_next_; }
  void set_dt_next(double dt) { dt_next_ = dt; }
  const NullSpaceInfo& null_space() const { return ns_; }
  const ContactAssembler& assembler() const { return asm_; }
  /// Velocities of the last solve (3 per particle, then 3 for the plate), m/s.
  const Eigen::VectorXd& velocities() const { return V_; }
  LinearSolver& solver() { return *solver_; }
  /// Forget reused factorizations (so a resumed run sees the same solver state as an uninterrupted one).
  void reset_solver_state() { solver_->invalidate(); }

 private:
  double choose_dt(const Sample& s, const ContactNetwork& net, const Eigen::VectorXd& V) const;
  /// Moves particles and plate of s by dt·V and returns the bond radii squared and indentations
  /// that E4 gives for the new geometry (s is modified; net is not).
  void move(Sample& s, const ContactNetwork& net, const Eigen::VectorXd& V, double dt,
            std::vector<double>& a2, std::vector<double>& h) const;
  SinteringLaw law_;
  StepControl ctl_;
  std::unique_ptr<LinearSolver> solver_;
  ContactAssembler asm_;
  ContactDetector det_;
  NullSpaceInfo ns_;
  Eigen::VectorXd F_, V_, V_half_, r_;
  std::vector<double> K_unpinned_;
  Sample half_;
  std::vector<double> a2_half_, h_half_, a2_new_, h_new_;
  double dt_next_ = 0.0;
};

/// Rate of indentation dh/dt (m/s) of contact c for velocities V (plate velocity at V[3N+2]).
double indentation_rate(const ContactNetwork& net, std::size_t c, const ContactGeometry& g,
                        const Eigen::VectorXd& V, int n_particles);

}  // namespace sinter
