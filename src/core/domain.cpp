#include "core/domain.hpp"

#include <algorithm>

namespace sinter {

Domain::Domain(const Sample& s, const ProcessGroup& group) : Domain(int(s.p.size())) {
  if (!s.share.active) return;
  share_ = &s.share;
  owned_ = {0, s.share.n_owned};
  n_global_ = s.share.n_global;
  if (!group.serial()) group_ = group;
}

Domain Domain::split(const Sample& s, const ProcessGroup& group) {
  Domain d(s, group);
  if (s.share.active) return d;
  d.owned_ = group.owned_particles(d.n_local_);
  d.group_ = group;
  return d;
}

int Domain::global_node(int a) const { return share_ ? share_->global_node(a, n_local_) : a; }

int Domain::local_of(int g) const {
  if (share_) return share_->local_of(g, n_local_);
  return g >= n_global_ ? n_local_ : g;
}

bool Domain::counts(int i, int j) const {
  if (!share_) return counts(i);
  const int lo = std::min(global_node(i), global_node(j));
  return lo >= share_->owned_begin && lo < share_->owned_begin + share_->n_owned;
}

}  // namespace sinter
