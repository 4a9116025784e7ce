#pragma once
/// The part of a sample a process works on: the particles it owns, its ghosts, the size of the
/// whole, and the reductions over the processes that hold the other parts. In the serial form the
/// owned range is every particle, there are no ghosts and every reduction is the identity, so a
/// loop over the owned particles followed by a reduction is written once for both.
#include <cstdint>
#include <vector>

#include "core/process_group.hpp"
#include "core/sample.hpp"

namespace sinter {

/// A view of one process's part of a sample (Sample::share) and the group its sums run over.
/// It refers to the sample's Share: build it where it is used, after the share last changed.
class Domain {
 public:
  /// The serial form: n particles, all owned, no ghosts, reductions the identity.
  explicit Domain(int n = 0) : n_local_(n), owned_{0, n}, n_global_(n) {}
  /// The domain of s on group: for a share, its owned particles and ghosts, with reductions over
  /// the group; for a whole sample, the serial form (every process holds all of it).
  Domain(const Sample& s, const ProcessGroup& group);
  /// For a whole sample on several processes, the work split over them: each counts the particles
  /// of group.owned_particles and the reductions run over the group. For a share, Domain(s, group).
  static Domain split(const Sample& s, const ProcessGroup& group);

  /// Particles held here (owned, then ghosts).
  int n_local() const { return n_local_; }
  /// Particles of the whole sample (the plate is node n_global()).
  int n_global() const { return n_global_; }
  /// The local particles this process owns (counts, in a split).
  NodeRange owned() const { return owned_; }
  int n_owned() const { return owned_.size(); }
  /// The local particles that are copies of other processes' own (empty unless a share).
  NodeRange ghosts() const { return share_ ? NodeRange{owned_.end, n_local_} : NodeRange{n_local_, n_local_}; }
  /// True for a share of a sample over several processes: ghosts to refresh, values to exchange.
  bool distributed() const { return share_ && group_.size() > 1; }
  /// The processes the reductions run over (one process in the serial form).
  const ProcessGroup& group() const { return group_; }

  /// Global node of local particle a (a = n_local(): the plate node n_global()).
  int global_node(int a) const;
  /// Local particle of global node g (n_local() for the plate), or −1 if it is not held here.
  int local_of(int g) const;

  /// True on the one process where a quantity of particle i counts: its owner.
  bool counts(int i) const { return owned_.contains(i); }
  /// True on the one process where the pair of local particles i, j counts: for a share, the owner
  /// of the end with the lower global node; otherwise, like counts(i), where i is counted.
  bool counts(int i, int j) const;

  /// Sum, largest and smallest value over the processes (the value itself in the serial form).
  double sum(double v) const { return group_.sum(v); }
  long sum(long v) const { return group_.sum(v); }
  double max(double v) const { return group_.max(v); }
  double min(double v) const { return group_.min(v); }
  /// Sums v element by element over the processes, in place (unchanged in the serial form).
  template <class T>
  void sum_in_place(std::vector<T>& v) const {
    group_.sum_in_place(v);
  }
  /// The ids (or values) of every process, in rank order (mine in the serial form).
  std::vector<std::int64_t> gather(const std::vector<std::int64_t>& mine) const { return group_.all_of(mine); }
  std::vector<double> gather(const std::vector<double>& mine) const { return group_.all_of(mine); }

 private:
  int n_local_ = 0;
  NodeRange owned_;
  int n_global_ = 0;
  const Share* share_ = nullptr;  // the sample's share, null for a whole sample
  ProcessGroup group_;
};

}  // namespace sinter
