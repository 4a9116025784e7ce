#include "assembly/block_system.hpp"

#include <algorithm>
#include <stdexcept>

namespace sinter {

void CsrMatrix::multiply(const Eigen::VectorXd& x, Eigen::VectorXd& y) const {
  y.resize(rows());
  for (int r = 0; r < rows(); ++r) {
    double s = 0.0;
    for (int k = rowptr[r]; k < rowptr[r + 1]; ++k) s += val[k] * x[col[k]];
    y[r] = s;
  }
}

void BlockPattern::build(int n_nodes, const std::vector<std::pair<int, int>>& edges, CsrMatrix& m,
                         NodeRange owned) {
  if (owned.begin < 0) owned = {0, n_nodes};
  n_nodes_ = n_nodes;
  owned_ = owned;
  const int n_own = owned.size(), b0 = owned.begin;
  nbr_start_.assign(n_own + 1, 1);  // self
  nbr_start_[0] = 0;
  for (const auto& e : edges) {
    if (owned.contains(e.first)) ++nbr_start_[e.first - b0 + 1];
    if (owned.contains(e.second)) ++nbr_start_[e.second - b0 + 1];
  }
  for (int k = 0; k < n_own; ++k) nbr_start_[k + 1] += nbr_start_[k];
  nbr_.resize(nbr_start_[n_own]);
  std::vector<int> fill(nbr_start_.begin(), nbr_start_.end() - 1);
  for (int k = 0; k < n_own; ++k) nbr_[fill[k]++] = b0 + k;
  for (const auto& e : edges) {
    if (owned.contains(e.first)) nbr_[fill[e.first - b0]++] = e.second;
    if (owned.contains(e.second)) nbr_[fill[e.second - b0]++] = e.first;
  }
  // The blocks of owned rows in the columns of nodes owned elsewhere, by column node.
  foreign_.clear();
  for (const auto& e : edges)
    if (owned.contains(e.first) != owned.contains(e.second))
      foreign_.emplace_back(owned.contains(e.first) ? std::make_pair(e.second, e.first) : e);
  std::sort(foreign_.begin(), foreign_.end());
  foreign_.erase(std::unique(foreign_.begin(), foreign_.end()), foreign_.end());
  // Sort and remove duplicate edges.
  std::vector<int> new_start(n_own + 1, 0);
  std::size_t w = 0;
  for (int k = 0; k < n_own; ++k) {
    auto b = nbr_.begin() + nbr_start_[k], e = nbr_.begin() + nbr_start_[k + 1];
    std::sort(b, e);
    auto u = std::unique(b, e);
    new_start[k] = int(w);
    for (auto it = b; it != u; ++it) nbr_[w++] = *it;
  }
  new_start[n_own] = int(w);
  nbr_.resize(w);
  nbr_start_ = std::move(new_start);

  m.n = 3 * n_nodes;
  m.row0 = 3 * b0;
  m.rowptr.assign(3 * n_own + 1, 0);
  row0_.resize(n_own);
  int off = 0;
  for (int k = 0; k < n_own; ++k) {
    const int len = 3 * (nbr_start_[k + 1] - nbr_start_[k]);
    row0_[k] = off;
    for (int r = 0; r < 3; ++r) {
      m.rowptr[3 * k + r] = off;
      off += len;
    }
  }
  m.rowptr[3 * n_own] = off;
  m.col.resize(off);
  m.val.assign(off, 0.0);
  for (int k = 0; k < n_own; ++k) {
    int p = row0_[k];
    for (int r = 0; r < 3; ++r)
      for (int a = nbr_start_[k]; a < nbr_start_[k + 1]; ++a)
        for (int c = 0; c < 3; ++c) m.col[p++] = 3 * nbr_[a] + c;
  }
  ++m.pattern_version;
}

bool BlockPattern::has(int I, int J) const {
  if (!owned_.contains(I)) return false;
  I -= owned_.begin;
  auto b = nbr_.begin() + nbr_start_[I], e = nbr_.begin() + nbr_start_[I + 1];
  auto it = std::lower_bound(b, e, J);
  return it != e && *it == J;
}

void BlockPattern::rows_with_block(int J, std::vector<int>& rows) const {
  if (owned_.contains(J)) {  // the pattern is symmetric: J's own row lists them
    const int k = J - owned_.begin;
    for (int a = nbr_start_[k]; a < nbr_start_[k + 1]; ++a)
      if (owned_.contains(nbr_[a])) rows.push_back(nbr_[a]);
    return;
  }
  auto it = std::lower_bound(foreign_.begin(), foreign_.end(), std::make_pair(J, -1));
  for (; it != foreign_.end() && it->first == J; ++it) rows.push_back(it->second);
}

int BlockPattern::offset(int I, int J) const {
  if (!owned_.contains(I)) throw std::logic_error("BlockPattern::offset: row of a node not owned");
  I -= owned_.begin;
  auto b = nbr_.begin() + nbr_start_[I], e = nbr_.begin() + nbr_start_[I + 1];
  auto it = std::lower_bound(b, e, J);
  if (it == e || *it != J) throw std::logic_error("BlockPattern::offset: block not in pattern");
  return row0_[I] + 3 * int(it - b);
}

}  // namespace sinter
