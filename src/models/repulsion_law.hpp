#pragma once
/// Stiff elastic repulsion with a short-range adhesive bond, used only to compact the green body.
///
/// Force on a contact, per unit stiffness k (so it is a length, m): F/k = h − h_eq for a bonded pair
/// (pulls back to a small overlap h_eq = adhesion_overlap·R*), F/k = h for an unbonded overlapping
/// pair, 0 otherwise. Positive pushes the surfaces apart. A pair bonds when it first overlaps and
/// unbonds when its gap exceeds break_gap·R*. Adhesion is what gives a loose (eps0 ≈ 0.5) green
/// body its connected network, as the van der Waals/binder forces do in a real green tape.
#include <Eigen/Core>
#include <algorithm>

#include "models/contact_law.hpp"
#include "models/law_params.hpp"

namespace sinter {

/// What the compaction law is given: the contact's geometry and whether the pair is bonded.
struct RepulsionInput : ContactInput {
  bool bonded = false;
};

/// Evaluates the compaction law for one contact; a contact law (contact_law.hpp) per unit stiffness.
struct RepulsionLaw {
  using Params = RepulsionParams;
  using Input = RepulsionInput;
  RepulsionParams p;
  /// The bond state after a contact reaches indentation h (m, negative = gap).
  bool bonded_after(double h, double r_star, bool bonded) const {
    if (h > 0) return true;
    if (-h > p.break_gap * r_star) return false;
    return bonded;
  }
  /// Updates the bond state for indentation h (m, negative = gap) and returns F/k (m): the packing's
  /// relaxation sweeps take this scalar form of respond().
  double excess(double h, double r_star, bool& bonded) const {
    bonded = bonded_after(h, r_star, bonded);
    if (bonded) return h - p.adhesion_overlap * r_star;
    return h > 0 ? h : 0.0;
  }
  /// Contact law: per unit stiffness, the block n nᵀ and the force −(F/k) n on i (pushed away).
  ContactResponse respond(const RepulsionInput& in) const {
    bool b = in.bonded;
    const double e = excess(in.h, in.r_star, b);
    ContactResponse r;
    if (e == 0.0 && !b) return r;
    r.C = in.n * in.n.transpose();
    r.f = -e * in.n;
    r.bound = 1.0;
    r.scale = std::abs(e);
    return r;
  }
  /// Contact law: no bond radius (the state is the bond flag, bonded_after).
  double grow(const RepulsionInput& in, double) const { return in.a2; }
  double step_error(const RepulsionInput&, double, double) const { return 0.0; }
  /// Contact law: the break gap, beyond which the state changes.
  double indentation_scale(const RepulsionInput& in, double floor) const {
    return std::max(p.break_gap, floor) * in.r_star;
  }
};
static_assert(is_contact_law<RepulsionLaw>::value, "RepulsionLaw is a contact law");

}  // namespace sinter
