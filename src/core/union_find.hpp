#pragma once
/// Disjoint sets over 0..n−1 with path halving; a set's root is its smallest member.
#include <algorithm>
#include <numeric>
#include <vector>

namespace sinter {

/// Union-find of the bonded clusters (null space, reduction).
struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(int n) : parent(std::size_t(n)) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int a) {
    while (parent[std::size_t(a)] != a) a = parent[std::size_t(a)] = parent[std::size_t(parent[std::size_t(a)])];
    return a;
  }
  void unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::size_t(std::max(a, b))] = std::min(a, b);
  }
};

}  // namespace sinter
