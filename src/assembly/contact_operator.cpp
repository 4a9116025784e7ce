#include "assembly/contact_operator.hpp"

#include <algorithm>

namespace sinter {

void ContactOperator::begin(int n_dofs, std::size_t contacts) {
  n_ = n_dofs;
  entries_.clear();
  if (entries_.capacity() < contacts) entries_.reserve(contacts + contacts / 8);
  pinned_.clear();
  touching_.clear();
}

void ContactOperator::set_pinning(const std::vector<int>& pinned_dofs, double diag) {
  pinned_ = pinned_dofs;
  diag_ = diag;
  touching_.clear();
  if (pinned_.empty()) return;
  mask_.assign(std::size_t(n_ / 3), 0);
  for (int d : pinned_) mask_[std::size_t(d / 3)] |= static_cast<unsigned char>(1u << (d % 3));
  for (std::size_t c = 0; c < entries_.size(); ++c) {
    const Entry& e = entries_[c];
    if (mask_[std::size_t(e.i)] || (e.j >= 0 && mask_[std::size_t(e.j)])) touching_.push_back(c);
  }
}

void ContactOperator::multiply(const double* x, double* y) const {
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
  if (pinned_.empty()) return;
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
