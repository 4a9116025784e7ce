#pragma once
/// The null-space analysis of a sample that may be one rank's share of a distributed one
/// (Sample::share): the decomposition layer's overloads of assembly/null_space.hpp, which holds
/// the serial analysis, the pinning and the types.
#include <Eigen/Core>

#include "assembly/contact_network.hpp"
#include "assembly/null_space.hpp"
#include "core/process_group.hpp"
#include "core/sample.hpp"

namespace sinter {

/// Builds the clusters and the pinned dofs of a sample that may be one rank's share of a distributed
/// one (Sample::share; collective then; serial: the analysis of assembly/null_space.hpp): the clusters are those of the whole network, found by a union-find of each
/// rank's contacts whose labels (each cluster's smallest global node, the serial anchor) are agreed
/// on with the ranks that hold the same particles. Per-particle fields index the local particles
/// (the plate is local node N_local), sizes and flags are the whole clusters', and the pinned dofs
/// are global: those of the local nodes and of the local clusters' anchors.
NullSpaceInfo analyze_null_space(const Sample& s, const ContactNetwork& net, bool plate_present,
                                 bool tangential_planes, const ProcessGroup& group);

/// Removes the null-space components from the local velocities V (3 per local particle, then the
/// plate) of a sample that may be a share (collective then): the clusters' means are summed over the ranks by their owners, and the
/// ghosts get the same correction as on the rank that owns them.
void remove_null_modes(const NullSpaceInfo& info, const Sample& s, Eigen::VectorXd& V, const ProcessGroup& group);

}  // namespace sinter
