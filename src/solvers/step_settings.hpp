#pragma once
/// Settings of the sintering steppers' time-step control (data only; the [sintering] table of the
/// case file). The algorithms that read them are in step_control.hpp.
#include "models/law_params.hpp"

namespace sinter {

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

}  // namespace sinter
