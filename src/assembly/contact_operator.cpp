#include "assembly/contact_operator.hpp"

#include <algorithm>

namespace sinter {

void ContactOperator::begin(int n_dofs, std::size_t contacts) {
  n_ = n_dofs;
  if (entries_.capacity() < contacts) entries_.reserve(contacts + contacts / 8);  // room to grow
  entries_.resize(contacts);
  pinned_.clear();
  touching_.clear();
}

void ContactOperator::set_layout(const NodeRange& owned, std::vector<int> ghosts) {
  owned_ = owned;
  if (ghosts != ghosts_) {
    ghosts_ = std::move(ghosts);
    ++layout_version_;
  }
}

int ContactOperator::local_node(int a) const {
  if (owned_.end < owned_.begin) return a;  // serial
  if (owned_.contains(a)) return a - owned_.begin;
  const auto it = std::lower_bound(ghosts_.begin(), ghosts_.end(), a);
  if (it == ghosts_.end() || *it != a) return -1;
  return owned_.size() + int(it - ghosts_.begin());
}

void ContactOperator::gather(const double* whole, double* local) const {
  const bool serial = owned_.end < owned_.begin;  // local = global
  const double* first = whole + (serial ? 0 : 3 * std::size_t(owned_.begin));
  const std::size_t own = std::size_t(owned_dofs());  // all of them in a serial run (no ghosts)
  std::copy(first, first + own, local);
  for (std::size_t g = 0; g < ghosts_.size(); ++g)
    std::copy(whole + 3 * std::size_t(ghosts_[g]), whole + 3 * std::size_t(ghosts_[g]) + 3, local + own + 3 * g);
}

void ContactOperator::set_pinning(const std::vector<int>& pinned_dofs, double diag) {
  diag_ = diag;
  pinned_.clear();
  touching_.clear();
  if (pinned_dofs.empty()) return;
  mask_.assign(std::size_t(n_ / 3), 0);
  const int owned_nodes = owned_dofs() / 3;
  bool any = false;
  for (int d : pinned_dofs) {
    const int a = local_node(d / 3);
    if (a < 0 || 3 * a >= n_) continue;  // neither owned nor a ghost here: no contact of this rank sees it
    any = true;
    mask_[std::size_t(a)] |= static_cast<unsigned char>(1u << (d % 3));
    if (a < owned_nodes) pinned_.push_back(3 * a + d % 3);
  }
  if (!any) return;
  for (std::size_t c = 0; c < entries_.size(); ++c) {
    const Entry& e = entries_[c];
    if (mask_[std::size_t(e.i)] || (e.j >= 0 && mask_[std::size_t(e.j)])) touching_.push_back(c);
  }
}

void ContactOperator::multiply(const double* x, double* y, bool pinned) const {
  std::fill(y, y + n_, 0.0);
  double d[3], f[3];
  for (const Entry& e : entries_) {
    const double* xi = x + 3 * std::size_t(e.i);
    d[0] = xi[0];
    d[1] = xi[1];
    d[2] = xi[2];
    double* yi = y + 3 * std::size_t(e.i);
    if (e.j >= 0) {
      const double* xj = x + 3 * std::size_t(e.j);
      d[0] -= xj[0];
      d[1] -= xj[1];
      d[2] -= xj[2];
      apply(e, d, f);
      double* yj = y + 3 * std::size_t(e.j);
      yj[0] -= f[0];
      yj[1] -= f[1];
      yj[2] -= f[2];
    } else {
      apply(e, d, f);
    }
    yi[0] += f[0];
    yi[1] += f[1];
    yi[2] += f[2];
  }
  if (!pinned || (touching_.empty() && pinned_.empty())) return;
  // The pinned columns are zero: take back what the pinned unknowns of x contributed...
  for (std::size_t c : touching_) {
    const Entry& e = entries_[c];
    const unsigned mi = mask_[std::size_t(e.i)], mj = e.j >= 0 ? mask_[std::size_t(e.j)] : 0u;
    for (int k = 0; k < 3; ++k) {
      d[k] = (mi >> k & 1u) ? x[3 * std::size_t(e.i) + std::size_t(k)] : 0.0;
      if (mj >> k & 1u) d[k] -= x[3 * std::size_t(e.j) + std::size_t(k)];
    }
    apply(e, d, f);
    for (int k = 0; k < 3; ++k) {
      y[3 * std::size_t(e.i) + std::size_t(k)] -= f[k];
      if (e.j >= 0) y[3 * std::size_t(e.j) + std::size_t(k)] += f[k];
    }
  }
  // ... and the pinned rows hold the diagonal alone.
  for (int p : pinned_) y[p] = diag_ * x[p];
}

void ContactOperator::release() {
  std::vector<Entry>().swap(entries_);
  std::vector<std::size_t>().swap(touching_);
  std::vector<unsigned char>().swap(mask_);
  pinned_.clear();
  n_ = 0;
}

}  // namespace sinter
