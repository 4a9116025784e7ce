#pragma once
/// Detection and removal of the null space of the contact-network operator K (docs/physics.md §5).
///
/// Nodes 0..N-1 are particles and node N is the top plate (3 dofs, x and y always pinned).
/// The null space of K has three sources, each treated deliberately:
///  - a particle with no bond: its 3 dofs are pinned (velocity 0);
///  - rigid x/y translation of every cluster connected through particle–particle bonds (planes
///    carry no tangential force when eta_plane = 0): one anchor particle's x and y are pinned, then
///    the cluster's mean x/y velocity is removed;
///  - rigid z translation of a cluster (connected through bonds and planes) that reaches neither
///    the bottom plane nor, through the plate, a grounded cluster: its anchor's z is pinned and its
///    mean z velocity is removed (it carries no net force, so its centroid does not move).
/// Pinning replaces a dof's row and column by the mean diagonal of K and its right-hand side by 0,
/// which leaves the sparsity pattern unchanged. The analysis of a distributed sample (one rank's
/// share) is in parallel/null_space_share.hpp.
#include <Eigen/Core>
#include <utility>
#include <vector>

#include "assembly/block_system.hpp"
#include "assembly/contact_network.hpp"

namespace sinter {

/// What the null-space analysis found, and how it is treated.
struct NullSpaceInfo {
  std::vector<int> xy_cluster;   ///< per particle: cluster through particle bonds (-1: no bond)
  std::vector<int> xy_size;      ///< particles per xy cluster
  std::vector<bool> xy_fixed;    ///< xy cluster held laterally by a tangential plane bond
  std::vector<int> z_cluster;    ///< per node (particles, then the plate): cluster through all bonds
  std::vector<int> z_size;       ///< particles per z cluster
  std::vector<bool> z_grounded;  ///< z cluster bonded (maybe through the plate) to the bottom
  std::vector<long> xy_label;    ///< per xy cluster: its anchor, the smallest (global) node in it
  std::vector<long> z_label;     ///< per z cluster: its anchor, the smallest (global) particle node in it
  std::vector<int> pinned_dofs;  ///< sorted list of pinned scalar dofs (global numbering)
  int isolated_particles = 0;    ///< particles with no bond at all
  int floating_clusters = 0;     ///< clusters of >= 2 particles bonded to no grounded plane
  bool plate_free = true;        ///< plate has no bond (its z is pinned)
  int label_rounds = 0;          ///< a share: rounds of exchanges the ranks took to agree on the labels
};

/// Builds the clusters and the pinned dofs. plate_present: the sample has a top plate node;
/// tangential_planes: plane bonds carry tangential force (eta_plane > 0).
NullSpaceInfo analyze_null_space(int n_particles, const ContactNetwork& net, bool plate_present,
                                 bool tangential_planes = false);

/// An entry of CsrMatrix::val that was replaced, and the value it held: (offset, value).
using SavedEntries = std::vector<std::pair<int, double>>;

/// Replaces pinned rows/columns of K by the mean diagonal and zeros F there. K has the block
/// pattern `pattern` (ContactAssembler::pattern()); only the pinned rows and the blocks in the pinned
/// columns are visited. If saved is given, it receives every replaced entry with its former value
/// (a handful, not a copy of K). K may hold some rows only (a distributed run): the mean diagonal
/// is then taken over the group's rows, and F may hold those rows only.
/// Returns the value the pinned diagonal entries got.
double apply_pinning(const NullSpaceInfo& info, CsrMatrix& K, const BlockPattern& pattern, Eigen::VectorXd& F,
                     SavedEntries* saved = nullptr, const ProcessGroup& group = ProcessGroup());

/// Swaps the saved values with those in K: after apply_pinning, one call restores the unpinned
/// matrix (saved then holds the pinned values), a second call pins it again.
void swap_entries(CsrMatrix& K, SavedEntries& saved);

/// Removes the null-space components from a solution V (mean x/y velocity of each laterally free
/// cluster, mean z velocity of each floating cluster), so V does not depend on which dof was pinned.
void remove_null_modes(const NullSpaceInfo& info, int n_particles, Eigen::VectorXd& V);

}  // namespace sinter
