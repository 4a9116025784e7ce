#include "parallel/share_clusters.hpp"

#include <algorithm>

namespace sinter {

std::vector<long> agree_labels(UnionFind& uf, const Sample& s, const std::vector<int>& shared, const Owners& own,
                               const ProcessGroup& g, const std::vector<long>* key, int* rounds) {
  const Share& sh = s.share;
  const int n = int(s.p.size());
  std::vector<long> lab(uf.parent.size(), kNoLabel);
  for (int a = 0; a < n; ++a) {
    long& l = lab[std::size_t(uf.find(a))];
    l = std::min(l, key ? (*key)[std::size_t(a)] : long(sh.global_node(a, n)));
  }
  const std::size_t P = std::size_t(g.size());
  if (rounds) *rounds = 0;
  for (;;) {
    if (rounds) ++*rounds;
    bool changed = false;
    // Each ghost's label goes to its owner, which lowers its cluster's and answers with its own.
    std::vector<std::vector<char>> send;
    std::vector<std::vector<int>> sent;
    to_owners(s, own, P, send, sent, [&](std::vector<char>& b, int a) { put_bytes(b, lab[std::size_t(uf.find(a))]); });
    std::vector<int> from;
    const std::vector<char> recv = g.exchange(send, &from);
    std::vector<int> asked;
    for (std::size_t at = 0; at < recv.size();) {
      const int a = int(get_bytes<long>(recv, at) - sh.owned_begin);
      const long l = get_bytes<long>(recv, at);
      long& mine = lab[std::size_t(uf.find(a))];
      if (l < mine) {
        mine = l;
        changed = true;
      }
      asked.push_back(a);
    }
    std::vector<std::vector<char>> reply(P);
    std::size_t e = 0;
    for (std::size_t q = 0; q < P; ++q)
      for (int b = 0; b < from[q]; b += int(2 * sizeof(long))) put_bytes(reply[q], lab[std::size_t(uf.find(asked[e++]))]);
    const std::vector<char> back = g.exchange(reply);
    std::size_t at = 0;
    for (std::size_t q = 0; q < P; ++q)
      for (int a : sent[q]) {
        const long l = get_bytes<long>(back, at);
        long& mine = lab[std::size_t(uf.find(a))];
        if (l < mine) {
          mine = l;
          changed = true;
        }
      }
    for (int x : shared) {
      long& mine = lab[std::size_t(uf.find(x))];
      const double m = g.min(mine == kNoLabel ? 1e300 : double(mine));
      const long l = m >= 1e300 ? kNoLabel : long(m);
      if (l < mine) {
        mine = l;
        changed = true;
      }
    }
    if (g.all_true(!changed)) break;
  }
  std::vector<long> out(uf.parent.size());
  for (std::size_t a = 0; a < out.size(); ++a) out[a] = lab[std::size_t(uf.find(int(a)))];
  return out;
}


std::vector<long> ghost_values(const Sample& s, const std::vector<long>& owned_value, const Owners& own,
                               const ProcessGroup& g) {
  const Share& sh = s.share;
  const int n = int(s.p.size());
  const std::size_t P = std::size_t(g.size());
  std::vector<std::vector<char>> send;
  std::vector<std::vector<int>> sent;
  to_owners(s, own, P, send, sent, [](std::vector<char>&, int) {});
  std::vector<int> from;
  const std::vector<char> recv = g.exchange(send, &from);
  std::vector<std::vector<char>> reply(P);
  std::size_t at = 0;
  for (std::size_t q = 0; q < P; ++q)
    for (int b = 0; b < from[q]; b += int(sizeof(long)))
      put_bytes(reply[q], owned_value[std::size_t(get_bytes<long>(recv, at) - sh.owned_begin)]);
  const std::vector<char> back = g.exchange(reply);
  std::vector<long> out(std::size_t(n - sh.n_owned));
  at = 0;
  for (std::size_t q = 0; q < P; ++q)
    for (int a : sent[q]) out[std::size_t(a - sh.n_owned)] = get_bytes<long>(back, at);
  return out;
}

}  // namespace sinter
