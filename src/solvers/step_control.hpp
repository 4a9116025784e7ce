#pragma once
/// Shared pieces of the sintering steppers: step-size control by the change of geometry per step,
/// indentation rates, and the geometry/bond update, each asking the contact law (contact_law.hpp)
/// for what is law-specific.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "assembly/contact_detection.hpp"
#include "assembly/contact_network.hpp"
#include "core/sample.hpp"
#include "models/law_registry.hpp"
#include "solvers/step_settings.hpp"

namespace sinter {

/// The law of contact c in a per-pair table: its two particles' material pair (a plane bond: the
/// particle's material).
template <class Table>
inline const auto& law_of(const Table& laws, const Sample& s, const ContactNetwork& net, std::size_t c) {
  const int mi = s.p.material[std::size_t(net.i[c])];
  return laws.of(mi, net.j[c] >= 0 ? s.p.material[std::size_t(net.j[c])] : mi);
}

/// What a law is given for contact c at geometry g, with bond radius² a2 (m²) and step dt (s).
inline ContactInput law_input(const ContactNetwork& net, std::size_t c, const ContactGeometry& g, double a2,
                              double dt) {
  ContactInput in;
  in.n = g.n;
  in.h = g.h;
  in.r_star = g.r_star;
  in.plane = net.kind[c] != ContactKind::Pair;
  in.a2 = a2;
  in.dt = dt;
  return in;
}

/// Rate of indentation dh/dt (m/s) of contact c for velocities V (plate velocity at V[3N+2]).
double indentation_rate(const ContactNetwork& net, std::size_t c, const ContactGeometry& g,
                        const Eigen::VectorXd& V, int n_particles);

/// Largest step (s) that keeps |Δh| (relative to each law's indentation_scale) and particle
/// displacements within ctl's limits for velocities V;
/// also bounded by ctl.dt_max and by dt_cap_growth (> 0). Throws NumericalError if nothing moves.
/// s may be one rank's share (Sample::share; V its local velocities): the limits are then taken over
/// the group that holds the shares (collective).
double accuracy_dt(const Sample& s, const ContactNetwork& net, const SinteringLaws& laws, const Eigen::VectorXd& V,
                   const StepControl& ctl, double dt_cap_growth, const ProcessGroup& group = ProcessGroup());

/// A-posteriori error ratio of a local-exact step of length dt with velocities V (accept if <= 1):
/// the larger of the largest contact law's step_error relative to max_dh (for the Bouvard–McMeeking
/// law the normal-force error of the step-averaged viscosity against the mid-step viscosity on the
/// actual path, relative to the sintering force) and the displacement ratio: u dt / (max_displacement · mean radius), with u the
/// largest relative velocity across a bond (Relative) or the largest particle speed (Absolute).
/// For a share, the largest ratios over the group (collective).
double step_error_ratio(const Sample& s, const ContactNetwork& net, const Eigen::VectorXd& V, double dt,
                        const SinteringLaws& laws, const StepControl& ctl, double* displacement_ratio = nullptr,
                        double* bond_ratio = nullptr, const ProcessGroup& group = ProcessGroup());

/// Moves particles and plate of s by dt·V and returns the bond radii squared that each contact's
/// law gives for the new geometry (its grow(), E4 for the sintering laws) and the indentations
/// (s is modified; net is not).
void move_geometry(Sample& s, const ContactNetwork& net, const SinteringLaws& laws, const Eigen::VectorXd& V,
                   double dt, std::vector<double>& a2, std::vector<double>& h);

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
