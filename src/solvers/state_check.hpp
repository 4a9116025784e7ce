#pragma once
/// Checks of a stepper's state that turn a silently wrong state into a located NumericalFault
/// (non-finite values, bond radii, particles leaving the domain). The tests that trigger each fault
/// on purpose go through the fault seam (solvers/fault_seam.hpp, solvers/injected_faults.hpp).
#include <Eigen/Core>
#include <string>
#include <functional>
#include <vector>

#include "assembly/block_system.hpp"
#include "assembly/contact_network.hpp"
#include "core/error.hpp"
#include "core/sample.hpp"

namespace sinter {

/// The region a particle centre must stay in (m): an axis-aligned box.
struct DomainBounds {
  Vec3 lo, hi;
};

/// The domain of a sintering or reduction stage: x ∈ [−m, lx+m], y ∈ [−m, ly+m], z ≥ 0 on a bottom
/// plane (≥ −m without one), z ≤ top_z under a top plate (≤ top_z + m when the top is free), with
/// m = max(lx, ly, top_z) / 2. A centre below the bottom plane or above the plate has passed through
/// it (an indentation larger than its radius); a centre half a sample width away has left the sample.
DomainBounds stage_domain(const Sample& s);

/// The domain of a stage with no box (reduction: free on all sides): the bounding box of the
/// particle centres grown on every side by half its largest extent plus the largest radius.
/// Of a share of a distributed sample (Sample::share), the whole sample's (collective on group).
DomainBounds free_domain(const Sample& s, const ProcessGroup& group = ProcessGroup());

/// "particle 12 (index 3)" or "the top plate" for unknown `dof` of a system with a node per
/// particle and the plate node last (global numbering when s is one rank's share).
std::string describe_dof(const Sample& s, long dof);

/// The id of the particle at global node `node` if this process holds it, else −1 (also for the plate).
std::int64_t particle_id(const Sample& s, long node);

/// Throws NumericalFault(NotFinite) naming the first particle (or the plate) whose entry of
/// V (3 per particle of s, then the plate node) is NaN or infinite; the fault's unknown is global. `what`: "velocity", "displacement";
/// `stage`: how the report names `step` ("step", "reduction increment").
void check_finite(const Sample& s, const Eigen::VectorXd& V, long step, const char* what, const char* stage = "step");

/// Throws NumericalFault(OutsideDomain) naming the first particle whose centre x + dt·V[a] (V null:
/// the current centre) is outside `d` or not finite, with its position, where it came from (`from`,
/// else the current centre) and the bounds.
void check_in_domain(const Sample& s, const Eigen::VectorXd* V, double dt, const DomainBounds& d, long step,
                     const std::vector<Vec3>* from = nullptr, const char* stage = "step");

/// Runs check() on every process of a group that holds shares of one sample (collective): when it
/// throws on any rank, every rank throws (its own error, or one saying another process failed), so
/// that all take the failure path together. On a serial group it only calls check().
void check_on_every_rank(const ProcessGroup& group, long step, const std::function<void()>& check);

/// Throws NumericalFault(BondRadius) naming the first contact whose bond radius² a2[c] is negative
/// or not finite, with both particles' ids and the value (a zero radius at first touch is allowed:
/// it carries no force).
void check_bond_radii(const Sample& s, const ContactNetwork& net, const std::vector<double>& a2, long step);

/// The particles (global ids) whose diagonal 3×3 block in K is not positive (a zero or negative
/// pivot: nothing holds them), at most `limit` of them. K has a node per particle and the plate last;
/// of a K that holds some rows only (a distributed run), the particles of those rows. K has the
/// block pattern `pattern` (its diagonal entries are read, not the whole of K).
std::vector<std::int64_t> unsupported_particles(const Sample& s, const CsrMatrix& K, const BlockPattern& pattern,
                                                std::size_t limit = 5);

}  // namespace sinter
