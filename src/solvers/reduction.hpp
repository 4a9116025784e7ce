#pragma once
/// The reduction stage NiO → Ni (docs/physics.md §6): the sintered bonds become elastic bonds, the reducing
/// particles shrink in increments, and after each increment the packing is brought to force
/// equilibrium by Newton's method on the sparse tangent stiffness, with bonds breaking and new
/// unilateral (Hertz) contacts forming along the way. Method and rules: docs/method.md, "Reduction".
#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "assembly/contact_assembly.hpp"
#include "assembly/contact_network.hpp"
#include "core/sample.hpp"
#include "models/elastic_bond.hpp"
#include "models/materials.hpp"
#include "parallel/partition.hpp"
#include "solvers/fault_seam.hpp"
#include "solvers/linear_solver.hpp"
#include "solvers/reduction_settings.hpp"
#include "solvers/state_check.hpp"

namespace sinter {

/// What one increment did.
struct IncrementRecord {
  double volume_loss = 0.0;       ///< ΔV reached
  double radius_factor = 1.0;     ///< r / r_before_reduction of the reducing particles
  int newton_iterations = 0;      ///< over all rounds and sub-increments
  int rounds = 0;                 ///< equilibrium solves (one more after each break/contact event)
  int cutbacks = 0;               ///< sub-increments added because Newton failed
  int bonds_broken = 0;           ///< in this increment
  int contacts_gained = 0;        ///< new unilateral contacts in this increment
  double residual = 0.0;          ///< final max |force| / (E_min r̄²)
  std::vector<double> residual_history;  ///< per Newton evaluation over the rounds of the last sub-increment
  double seconds = 0.0;
  double t_assembly = 0.0, t_solve = 0.0, t_contacts = 0.0;  ///< s
  long factorizations = 0;
};

/// Counts of the elastic network now.
struct ReductionCounts {
  long bonds = 0;            ///< intact bonds
  long bonds_broken = 0;     ///< since the start of reduction
  long contacts = 0;         ///< unilateral contacts in the list (touching or not)
  long touching = 0;         ///< of which touch now (overlap > 0)
  long loose = 0;            ///< particles with no intact bond (held in place, see docs)
  long detached_clusters = 0;  ///< bonded clusters other than the largest one
  long largest_cluster = 0;  ///< particles in the largest bonded cluster
};

/// Elastic properties of a bond between materials a and b: the weaker side's modulus and Poisson
/// ratio, the smaller strength (a bond is as stiff and as strong as its weaker side).
ElasticParams bond_params(const Material& a, const Material& b);

/// Drives the reduction of one sintered state.
class Reducer {
 public:
  /// s and net: a sintered state (its bonds become elastic bonds, stress-free at the current
  /// geometry); mats: elastic properties per material; the sample is free on all sides.
  /// group: the processes the Newton systems are split over (as QuasiStaticSinterer's); every rank
  /// holds the whole state, or its share of it (Sample::share: its own particles, their ghosts within
  /// ghost_halo, the contacts of its own particles; docs/method.md, "Distributed runs"), and calls
  /// every member alike. The solver must work on the same group.
  Reducer(const Sample& s, const ContactNetwork& net, const MaterialTable& mats, const ReductionSettings& set,
          std::unique_ptr<LinearSolver> solver, const ProcessGroup& group = ProcessGroup());
  /// Shrinks the reducing particles to volume loss dv (> the current one) and finds the
  /// equilibrium, cutting the increment back when Newton fails. Throws NumericalError (state kept
  /// at the last equilibrium) when max_cutbacks is spent.
  IncrementRecord advance_to(double dv);
  /// The current state; radii are the shrunk radii.
  const Sample& sample() const { return s_; }
  /// The current contacts in the form the analysis reads: intact bonds (bond radius a = a₀·min(s_i, s_j))
  /// and touching unilateral contacts (a² = R* h, the Hertz contact radius).
  ContactNetwork network() const;
  ReductionCounts counts() const;
  /// Moves every particle by t (m): a rigid translation, which changes no force (used to keep the
  /// sample's bottom surface where it was, so measuring regions stay comparable).
  void translate(const Vec3& t) {
    for (auto& x : s_.p.x) x += t;
    for (auto& x : x_fetched_) x += t;
  }
  /// The halo (m) of the ghosts a share needs: the contact reach of two largest radii (radii only
  /// shrink in reduction) and a margin of one, half of which the particles may move (relative to a
  /// rigid translation) before the ghosts are fetched anew.
  static double ghost_halo(const Sample& s) { return 3.0 * s.max_radius(); }
  /// Ghost fetches after the first (a share; 0 otherwise).
  long ghost_refreshes() const { return ghost_refreshes_; }
  double volume_loss() const { return dv_; }
  /// Reducing particles' radius factor for a volume loss dv: (1 − dv)^{1/3}.
  static double radius_factor(double dv);
  /// Force scale E_min r̄² (N) of the convergence test.
  double force_scale() const { return force_scale_; }
  /// Elastic energy of the current state (bonds and Hertz contacts), J; collective on a process group.
  double energy() { return evaluate(s_.p.x, false, nullptr); }
  /// The same energy as the Newton iterations take it, summed during an assembly (collective).
  double assembled_energy() {
    update_pins();
    return evaluate(s_.p.x, true, &R_);
  }
  /// Max |residual force| (N) at the current positions, over the unpinned dofs.
  double residual_force();
  const LinearSolver& solver() const { return *solver_; }
  /// Plugs a test's fault injector into the seam (solvers/fault_seam.hpp); its steps count
  /// increments, i.e. calls of advance_to, from 1.
  void set_faults(FaultSeam faults) { faults_ = std::move(faults); }

 private:
  struct Bond {
    int i, j;
    double a0;        // bond radius at the start of reduction, m
    double ci, cj;    // distances from the centres to the neck plane at the start, m
    Vec3 n0;          // axis at the start (unit, i → j)
    int law;          // index into laws_
    HertzLaw hertz;   // the pair's contact once the bond is broken
    bool broken = false;
  };
  struct Contact {
    int i, j;
    int bond;         // the broken bond this contact replaces (its rest length is the contact distance), −1: none
    HertzLaw hertz;
  };
  struct Saved {      // state at the start of an increment (for cut-backs)
    std::vector<Vec3> x;
    std::vector<char> broken;
    std::size_t contacts = 0;
    double f = 1.0;
  };
  // Shrink factor of particle k at the current reducing factor.
  double factor(int k) const { return reducing_[std::size_t(k)] ? f_ : 1.0; }
  double rest_length(const Bond& b) const { return factor(b.i) * b.ci + factor(b.j) * b.cj; }
  double bond_radius(const Bond& b) const { return b.a0 * std::min(factor(b.i), factor(b.j)); }
  // Newton on the current bond and contact set; false if it did not converge (or a solve failed).
  bool equilibrate(IncrementRecord& rec, double tolerance);
  // Solves K dx = R_ for the Newton direction dx_ (dxo_ on a share) to relative residual eta;
  // false (last_failure_ set) when the solve fails.
  bool newton_direction(IncrementRecord& rec, double eta);
  // Backtracking (Armijo) line search from energy W along dx_ with slope dW/dα; on success the
  // positions are the accepted trial and alpha its step.
  bool line_search(double W, double slope, double& alpha);
  // Energy (J) of contact c of active_ at positions x, and with blk its block and force.
  double contact_entry(const std::vector<Vec3>& x, std::size_t c, ContactBlock* blk) const;
  static constexpr double kRoundTolerance = 1e-4;  // of the rounds that find bonds to break (see advance_to)
  // Energy (J) at positions x, and with grad=true the residual R = −∇W and tangent into the assembler.
  double evaluate(const std::vector<Vec3>& x, bool assemble, Eigen::VectorXd* R);
  // Breaks every overstressed bond; returns how many.
  int break_bonds();
  // Adds unilateral contacts for overlapping pairs without one; returns how many.
  int detect_contacts(double& seconds);
  // Recomputes loose particles, cluster anchors and the pinned dofs.
  void update_pins();
  void update_pins_share();
  // The rank where the energy and the counts of pair (i, j) (local indices) go.
  bool counts_here(int i, int j) const;
  // A share: fetches the ghosts anew when some particle has moved half a largest radius since the
  // last fetch, renumbering the bonds, contacts and per-particle state (collective).
  void refresh_ghosts_if_moved();
  // Sets the radii from the current shrink factor (and a share's whole mean and largest radius; collective).
  void set_radii();
  // Sets the pinned entries of a vector of K's rows to zero.
  void zero_pinned_rows(Eigen::VectorXd& rows) const;

  Sample s_;
  std::vector<double> r0_;
  std::vector<char> reducing_;
  std::vector<std::int64_t> id_;
  std::vector<ElasticBondLaw> laws_;
  std::vector<ElasticParams> mat_params_;
  std::vector<Bond> bonds_;
  std::vector<Contact> contacts_;
  ReductionSettings set_;
  std::unique_ptr<LinearSolver> solver_;
  ContactAssembler asm_;
  ProcessGroup group_;
  ContactNetwork active_;      // every bond (broken ones contribute nothing) then every contact, as pairs
  std::vector<int> pinned_;    // pinned scalar dofs (sorted), global numbering
  std::vector<int> pinned_local_;  // the same in the local vectors (3 per particle of s_, the plate last)
  bool share_ = false;         // s_ is one rank's share of a distributed sample
  GhostExchange ghosts_;       // a share: the ghosts' displacements from their owners
  Eigen::VectorXd dxo_, xo_, yo_;  // a share: the solve's rows; the operator's local vectors
  std::vector<Vec3> x_fetched_;    // a share: own centres at the last ghost fetch (translated alike)
  long ghost_refreshes_ = 0;
  std::vector<char> loose_;
  long detached_ = 0, largest_ = 0, broken_total_ = 0;
  double f_ = 1.0, dv_ = 0.0;
  double force_scale_ = 1.0, mean_radius_ = 0.0;
  Eigen::VectorXd R_, dx_, xyz_, lin_;  // lin_: linear residual R − K dx of the last Newton step
  std::vector<Vec3> trial_;
  std::vector<Vec3> last_dx_;  // displacement of the last accepted sub-increment (predictor)
  double last_df_ = 0.0;       // its change of the radius factor
  DomainBounds domain_;        // where the particle centres must stay
  long increment_ = 0;         // calls of advance_to so far
  std::string last_failure_;   // why the last failed sub-increment failed (for the report)
  Eigen::Index worst_dof_ = -1;  // unknown with the largest residual at the last Newton iterate
  FaultSeam faults_;
};

}  // namespace sinter
