#pragma once
/// Stiff elastic repulsion with a short-range adhesive bond, used only to compact the green body.
///
/// Force on a contact, per unit stiffness k (so it is a length, m): F/k = h − h_eq for a bonded pair
/// (pulls back to a small overlap h_eq = adhesion_overlap·R*), F/k = h for an unbonded overlapping
/// pair, 0 otherwise. Positive pushes the surfaces apart. A pair bonds when it first overlaps and
/// unbonds when its gap exceeds break_gap·R*. Adhesion is what gives a loose (eps0 ≈ 0.5) green
/// body its connected network, as the van der Waals/binder forces do in a real green tape.
namespace sinter {

/// Parameters of the compaction contact law, relative to R*.
struct RepulsionParams {
  double adhesion_overlap = 0.005;  ///< h_eq / R* of a bonded pair
  double break_gap = 0.05;          ///< gap / R* at which a bond is lost
};

/// Evaluates the compaction law for one contact.
struct RepulsionLaw {
  RepulsionParams p;
  /// Updates the bond state for indentation h (m, negative = gap) and returns F/k (m).
  double excess(double h, double r_star, bool& bonded) const {
    if (h > 0) bonded = true;
    else if (-h > p.break_gap * r_star) bonded = false;
    if (bonded) return h - p.adhesion_overlap * r_star;
    return h > 0 ? h : 0.0;
  }
};

}  // namespace sinter
