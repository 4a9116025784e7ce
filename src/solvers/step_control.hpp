#pragma once
/// Shared pieces of the sintering steppers: step-size control by the change of geometry per step,
/// indentation rates, and the geometry/bond update of E4.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "assembly/contact_detection.hpp"
#include "assembly/contact_network.hpp"
#include "core/sample.hpp"
#include "models/sintering_law.hpp"

namespace sinter {

/// The law of contact c: its two particles' material pair (a plane bond: the particle's material).
inline const SinteringLaw& law_of(const SinteringLaws& laws, const Sample& s, const ContactNetwork& net,
                                  std::size_t c) {
  const int mi = s.p.material[std::size_t(net.i[c])];
  return laws.pair(mi, net.j[c] >= 0 ? s.p.material[std::size_t(net.j[c])] : mi);
}

/// Time-integration scheme of the quasi-static stepper.
enum class Integrator {
  Euler,          ///< one solve per step, first order
  Midpoint,       ///< predictor and corrector solves, second order
  LaggedMidpoint  ///< midpoint with the previous step's velocities as predictor: one solve per step
};

/// How the bond growth (E4) enters the contact viscosity within a step.
enum class BondIntegration {
  LocalExact,  ///< c_n averaged over the step along the force-free E2+E4 path (default; see SinteringLaw)
  Frozen       ///< c_n from the bond radius at the start of the (sub)step: the textbook scheme
};

/// What the displacement limit of a step measures.
enum class DisplacementMeasure {
  Relative,  ///< relative displacement of the two sides of each bond (default): the change of contact
             ///< geometry; uniform densification or rigid motion of the sample does not count
  Absolute   ///< displacement of each particle: also limits the collective shrinkage per step
};

/// Step-size control: accuracy limits on the change of geometry per step (no stability limit).
struct StepControl {
  Integrator integrator = Integrator::LaggedMidpoint;
  double max_dh = 1.0;          ///< frozen bonds: max |Δh| per step relative to max(a²/(4R*), h_floor·R*)
                                ///< (= Δh/h for a Coble bond); local-exact: max relative deviation of
                                ///< the bond growth from the force-free law (see step_error_ratio)
  double h_floor = 1e-3;        ///< frozen bonds: floor of the indentation scale, relative to R*
  double max_displacement = 0.1;   ///< max displacement per step relative to the mean radius (see below)
  DisplacementMeasure displacement = DisplacementMeasure::Relative;  ///< what max_displacement limits
  double displacement_slack = 1.25;  ///< local-exact: a step whose displacement exceeds the limit by
                                     ///< less than this factor is kept (the next one is shortened)
  double growth = 2.0;          ///< max ratio dt_new / dt_old
  double fast_growth = 10.0;    ///< local-exact: max ratio while the error ratio is below fast_growth_ratio
  double fast_growth_ratio = 0.05;  ///< error ratio below which a step is far from every accuracy limit
  double dt_max = 0.0;          ///< s; 0 = no limit
  double fixed_dt = 0.0;        ///< s; > 0 disables adaptivity (time-step convergence studies)
  double equilibrium_tol = 1e-6;  ///< max force residual relative to the largest sintering force
  /// Midpoint integrators: also form the contacts that touch at the mid-step geometry before the
  /// mid-step solve, so a contact forming during a step is early or late by at most dt/2 (unbiased)
  /// instead of always late by up to dt (a first-order error in dt).
  bool midstep_contacts = true;
  InitialBond initial_bond = InitialBond::Coble;
  BondIntegration bond_integration = BondIntegration::LocalExact;
  double pattern_skin = -1.0;   ///< pairs closer than this gap (× mean radius) enter the sparsity
                                ///< pattern ahead of bonding, so the pattern survives new contacts;
                                ///< < 0: the backend's choice (PatternPreference, linear_solver.hpp)
  double ordering_skin = 0.05;  ///< pairs closer than this gap (× mean radius) join the graph that
                                ///< the CHOLMOD node ordering is computed on (not the matrix), so the
                                ///< ordering stays good as they bond
  int max_retries = 4;          ///< step-size reductions per step when the a-posteriori check fails
};


/// Rate of indentation dh/dt (m/s) of contact c for velocities V (plate velocity at V[3N+2]).
double indentation_rate(const ContactNetwork& net, std::size_t c, const ContactGeometry& g,
                        const Eigen::VectorXd& V, int n_particles);

/// Largest step (s) that keeps |Δh| and particle displacements within ctl's limits for velocities V;
/// also bounded by ctl.dt_max and by dt_cap_growth (> 0). Throws NumericalError if nothing moves.
/// s may be one rank's share (Sample::share; V its local velocities): the limits are then taken over
/// the group that holds the shares (collective).
double accuracy_dt(const Sample& s, const ContactNetwork& net, const Eigen::VectorXd& V, const StepControl& ctl,
                   double dt_cap_growth, const ProcessGroup& group = ProcessGroup());

/// A-posteriori error ratio of a local-exact step of length dt with velocities V (accept if <= 1):
/// the larger of max_c |c_eff − c_n(a²_mid)|·|dh/dt| / (max_dh · f_s) — the normal-force error of the
/// step-averaged viscosity against the mid-step viscosity on the actual path, relative to the
/// sintering force — and the displacement ratio: u dt / (max_displacement · mean radius), with u the
/// largest relative velocity across a bond (Relative) or the largest particle speed (Absolute).
/// For a share, the largest ratios over the group (collective).
double step_error_ratio(const Sample& s, const ContactNetwork& net, const Eigen::VectorXd& V, double dt,
                        const SinteringLaws& laws, const StepControl& ctl, double* displacement_ratio = nullptr,
                        double* bond_ratio = nullptr, const ProcessGroup& group = ProcessGroup());

/// Moves particles and plate of s by dt·V and returns the bond radii squared and indentations that
/// E4 gives for the new geometry (s is modified; net is not).
void move_geometry(Sample& s, const ContactNetwork& net, const Eigen::VectorXd& V, double dt,
                   std::vector<double>& a2, std::vector<double>& h);

/// Adds every touching contact not yet in net, with its initial bond radius from `rule`; returns
/// how many were added (shared by the implicit and explicit steppers). Collective on a group of
/// several processes: the search is split over them, the additions are the serial ones. A share
/// (Sample::share) searches its own particles and ghosts alone; the count is then its own.
int form_new_bonds(const Sample& s, ContactNetwork& net, ContactDetector& det, InitialBond rule,
                   const ProcessGroup& group = ProcessGroup());

/// Per-step figures for the history.
struct StepRecord {
  double dt = 0.0;
  int iterations = 0;            ///< linear-solver iterations (all solves of the step); explicit: substeps
  int factorizations = 0;
  double residual = 0.0;         ///< max force residual / max sintering force, last solve
  double t_contacts = 0.0, t_assembly = 0.0, t_solve = 0.0;  ///< wall seconds
  int new_contacts = 0;
  int isolated = 0, floating = 0;
  int solves = 0;                ///< linear solves in the step (predictor, retries, corrector)
  double error_ratio = 0.0;      ///< a-posteriori error ratio of the accepted step (<= 1)
  double displacement_ratio = 0.0;  ///< part of error_ratio due to particle displacement
};

}  // namespace sinter
