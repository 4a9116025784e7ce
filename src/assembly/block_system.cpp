#include "assembly/block_system.hpp"

#include <algorithm>
#include <stdexcept>

namespace sinter {

void CsrMatrix::multiply(const Eigen::VectorXd& x, Eigen::VectorXd& y) const {
  y.resize(n);
  for (int r = 0; r < n; ++r) {
    double s = 0.0;
    for (int k = rowptr[r]; k < rowptr[r + 1]; ++k) s += val[k] * x[col[k]];
    y[r] = s;
  }
}

void BlockPattern::build(int n_nodes, const std::vector<std::pair<int, int>>& edges, CsrMatrix& m) {
  n_nodes_ = n_nodes;
  nbr_start_.assign(n_nodes + 1, 1);  // self
  nbr_start_[0] = 0;
  for (const auto& e : edges) {
    ++nbr_start_[e.first + 1];
    ++nbr_start_[e.second + 1];
  }
  for (int k = 0; k < n_nodes; ++k) nbr_start_[k + 1] += nbr_start_[k];
  nbr_.resize(nbr_start_[n_nodes]);
  std::vector<int> fill(nbr_start_.begin(), nbr_start_.end() - 1);
  for (int k = 0; k < n_nodes; ++k) nbr_[fill[k]++] = k;
  for (const auto& e : edges) {
    nbr_[fill[e.first]++] = e.second;
    nbr_[fill[e.second]++] = e.first;
  }
  // Sort and remove duplicate edges.
  std::vector<int> new_start(n_nodes + 1, 0);
  std::size_t w = 0;
  for (int k = 0; k < n_nodes; ++k) {
    auto b = nbr_.begin() + nbr_start_[k], e = nbr_.begin() + nbr_start_[k + 1];
    std::sort(b, e);
    auto u = std::unique(b, e);
    new_start[k] = int(w);
    for (auto it = b; it != u; ++it) nbr_[w++] = *it;
  }
  new_start[n_nodes] = int(w);
  nbr_.resize(w);
  nbr_start_ = std::move(new_start);

  m.n = 3 * n_nodes;
  m.rowptr.assign(m.n + 1, 0);
  row0_.resize(n_nodes);
  int off = 0;
  for (int k = 0; k < n_nodes; ++k) {
    const int len = 3 * (nbr_start_[k + 1] - nbr_start_[k]);
    row0_[k] = off;
    for (int r = 0; r < 3; ++r) {
      m.rowptr[3 * k + r] = off;
      off += len;
    }
  }
  m.rowptr[m.n] = off;
  m.col.resize(off);
  m.val.assign(off, 0.0);
  for (int k = 0; k < n_nodes; ++k) {
    int p = row0_[k];
    for (int r = 0; r < 3; ++r)
      for (int a = nbr_start_[k]; a < nbr_start_[k + 1]; ++a)
        for (int c = 0; c < 3; ++c) m.col[p++] = 3 * nbr_[a] + c;
  }
  ++m.pattern_version;
}

bool BlockPattern::has(int I, int J) const {
  if (I < 0 || I >= n_nodes_) return false;
  auto b = nbr_.begin() + nbr_start_[I], e = nbr_.begin() + nbr_start_[I + 1];
  auto it = std::lower_bound(b, e, J);
  return it != e && *it == J;
}

int BlockPattern::offset(int I, int J) const {
  auto b = nbr_.begin() + nbr_start_[I], e = nbr_.begin() + nbr_start_[I + 1];
  auto it = std::lower_bound(b, e, J);
  if (it == e || *it != J) throw std::logic_error("BlockPattern::offset: block not in pattern");
  return row0_[I] + 3 * int(it - b);
}

}  // namespace sinter
