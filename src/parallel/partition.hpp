#pragma once
/// The distributed particle state of a sintering run: each rank holds the particles it owns (a
/// consecutive range of the whole sample's spatial numbering, ProcessGroup::owned_particles) and
/// ghosts, copies of other ranks' particles within a halo distance of its own, with the contacts
/// that touch its own particles (Sample::share, docs/method.md "Distributed runs").
#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <vector>

#include "assembly/contact_network.hpp"
#include "assembly/contact_operator.hpp"
#include "core/sample.hpp"
#include "core/process_group.hpp"

namespace sinter {

/// A particle as it travels between ranks (ghost fetches, spatial_part, the packing's ghosts):
/// id, centre and radius (m), its global node (where the receiver needs it), material, species, layer.
struct ParticleRecord {
  std::int64_t id;
  double x, y, z, r;
  int node, material, species, layer;
};
/// The record of particle a of p, with global node `node`.
ParticleRecord record_of(const Particles& p, std::size_t a, int node = 0);
/// Appends the particle of a record to p.
void add_particle(Particles& p, const ParticleRecord& g);

/// Distance (m) from point p to the box [lo, hi] (0 inside; +inf for an empty box, lo[0] > hi[0]);
/// along an axis with period[k] > 0 (a periodic x or y) over the images p ± period too.
double box_distance(const Vec3& p, const double* lo, const double* hi, const double* period);

/// The whole sample's mean radius (m) from this rank's sum of its own particles' radii (collective):
/// the ranks' sums added in rank order, so that a share made from the whole state and one read by
/// ranges (io/snapshot.hpp, read_snapshot_part) have the same bits.
double whole_mean_radius(double own_sum, long n_global, const ProcessGroup& group);

/// Sets a share's whole-sample mean and largest radius from its own particles' radii (collective):
/// the mean by whole_mean_radius, the largest the maximum over the ranks.
void set_whole_radii(Sample& s, const ProcessGroup& group);

/// This rank's owned part of a whole sample (every rank holds the whole): `owned`, a share without
/// ghosts (the particles of group.owned_particles(N), the whole's mean and largest radius); `ends`,
/// the contacts with an owned end, in the network's order, with i and j global nodes (j = −1 for a
/// plane). complete_share makes a share of it.
void owned_part(const Sample& whole, const ContactNetwork& whole_net, const ProcessGroup& group, Sample& owned,
                ContactNetwork& ends);

/// Makes a share of an owned part (owned_part, or read_snapshot_part; collective): fetches the ghosts
/// within `halo` (m) of the owned particles from their owners, and the other ends of the contacts,
/// renumbers the contacts locally and puts them in the canonical order (sort_contacts_globally).
void complete_share(Sample& s, ContactNetwork& net, const ProcessGroup& group, double halo);

/// This rank's share of a whole sample and its network (every rank holds the whole; collective):
/// the owned particles of group.owned_particles(N), the ghosts within `halo` (m) of them, and the
/// contacts with an owned end, in local indices, in the canonical order (owned_part, then
/// complete_share). On a serial group the share is the whole sample, inactive.
void make_share(const Sample& whole, const ContactNetwork& whole_net, const ProcessGroup& group, double halo,
                Sample& local, ContactNetwork& net);

/// Replaces the ghosts of a share by the owners' current copies of every particle within `halo` (m)
/// of an owned one (collective): each rank sends its particles near another rank's bounding box to
/// it, no rank holds the whole. The contacts keep their particles (renumbered). Each of `fields`
/// (3 values per local particle, then 3 for the plate; empty ones are skipped) is renumbered alike,
/// the ghosts' values coming from their owners.
void refresh_ghosts(Sample& s, ContactNetwork& net, const ProcessGroup& group, double halo,
                    const std::vector<Eigen::VectorXd*>& fields = {});

/// Sends the values of each rank's own particles to the ranks that hold them as ghosts, and the
/// plate's from the rank that owns it (the last) to the others: 3 values per node, each rank
/// receiving only what its share needs (its ghosts), not the whole vector.
class GhostExchange {
 public:
  /// Makes the plan for the share's ghosts, unless they are those of the last plan on every rank
  /// (collective).
  void prepare(const Sample& s, const ProcessGroup& group);
  /// v: 3 per local particle, then 3 for the plate; sets the ghosts' entries (and, except on the
  /// plate's owner, the plate's) to their owners' (collective).
  void fill(Eigen::VectorXd& v, const ProcessGroup& group) const;
  /// Nodes whose values this rank receives per fill (its ghosts, and the plate's copy).
  long received() const { return long(recv_local_.size()); }

 private:
  std::vector<int> ghosts_;                 // the ghost nodes the plan is for
  int n_local_ = -1;                        // the share's particle count then
  std::vector<std::vector<int>> send_;      // per rank: the local nodes whose values go there, in order
  std::vector<int> recv_local_;             // the local node of each value received, in arrival order
};

/// K v on a share's rows (its own particles, and the plate on the last rank) from the contacts'
/// blocks of op (unpinned), for v a local vector of s (3 per local particle, then the plate): xo and
/// yo are op's local vectors, the product is yo's first entries (as many as the rank has rows).
void share_product(const ContactOperator& op, const Sample& s, const Eigen::VectorXd& v, Eigen::VectorXd& xo,
                   Eigen::VectorXd& yo);

/// The particles this rank owns in the spatial order of a whole sample that no rank holds
/// (collective): every rank passes its part of the whole (`mine`, any split of it), and receives
/// the particles group.owned_particles(N) of the whole's order by spatial_key (cells of `cell` m from
/// the lowest corner of the whole's centres), ties by id, in that order; so that for a whole sample
/// in id order it is the part of the order spatial_order gives. Sets `owned_begin` (the first one's
/// place in that order) and `n_whole` (N). A sample sort: two personalized all-to-alls.
Particles spatial_part(const Particles& mine, double cell, const ProcessGroup& group, int& owned_begin, int& n_whole);

/// Puts the contacts of a share in a canonical order (by the global nodes of their ends, then kind),
/// the same on every rank for the contacts two ranks hold, and independent of how the run got here
/// (a resumed run then continues exactly like an uninterrupted one).
void sort_contacts_globally(const Sample& s, ContactNetwork& net);

/// True on the one rank where the pair of local particles i and j of a distributed sample counts:
/// the owner of the one with the lower global node (always, for a whole sample).
inline bool counts_here(const Sample& s, int i, int j) {
  const Share& sh = s.share;
  if (!sh.active) return true;
  const int n = int(s.p.size());
  const int lo = std::min(sh.global_node(i, n), sh.global_node(j, n));
  return lo >= sh.owned_begin && lo < sh.owned_begin + sh.n_owned;
}

/// True on the one rank where contact c of a distributed sample counts (for sums, and for the
/// snapshot): the owner of its particle of lowest global node (of its particle, for a plane contact).
inline bool counts_here(const Sample& s, const ContactNetwork& net, std::size_t c) {
  if (!s.share.active) return true;
  if (net.kind[c] != ContactKind::Pair) return net.i[c] < s.share.n_owned;
  return counts_here(s, net.i[c], net.j[c]);
}

/// Particles owned here (all of them in a whole sample).
inline int owned_count(const Sample& s) { return s.share.active ? s.share.n_owned : int(s.p.size()); }

/// The processes the whole-sample quantities of s (sums, bounds, checks) are reduced over: the group
/// for a share of a distributed sample, none for a whole sample (every rank holds all of it).
inline ProcessGroup share_group(const Sample& s, const ProcessGroup& group) {
  return s.share.active && !group.serial() ? group : ProcessGroup();
}

/// Particles and pair contacts of the whole sample (summed over the ranks of a share; collective).
long whole_particles(const Sample& s, const ProcessGroup& group);
long whole_pair_contacts(const Sample& s, const ContactNetwork& net, const ProcessGroup& group);
long whole_contacts(const Sample& s, const ContactNetwork& net, const ProcessGroup& group);

}  // namespace sinter
