#pragma once
/// Clusters of a distributed sample (Sample::share) that span several ranks: each rank unites its
/// contacts' particles locally, and the clusters are joined across ranks by agreeing on a label,
/// the smallest global particle node of the whole cluster. Used by the null-space analysis and the
/// percolation analysis of shares.
#include <array>
#include <limits>
#include <map>
#include <vector>

#include "core/sample.hpp"
#include "core/union_find.hpp"
#include "core/process_group.hpp"

namespace sinter {

/// No label (a union-find node without a particle).
constexpr long kNoLabel = std::numeric_limits<long>::max();

/// The rank that owns each global particle node (ProcessGroup::owned_nodes); with by_id, the rank
/// that keeps the totals of a label that is a particle id (id mod P) instead.
struct Owners {
  const ProcessGroup& g;
  int nodes;  // particles + the plate
  bool by_id = false;
  int of(long key) const { return by_id ? int(key % g.size()) : g.owner_of_node(int(key), nodes); }
};

/// Sends each (key, values) entry to the owner of key; the owner sums the values of equal keys in
/// rank order and every entry gets its key's totals back (collective). K values per entry.
template <int K>
std::vector<std::array<double, K>> total_by_owner(const std::vector<long>& keys,
                                                  const std::vector<std::array<double, K>>& values,
                                                  const Owners& own, const ProcessGroup& g) {
  const std::size_t P = std::size_t(g.size());
  std::vector<std::vector<char>> send(P);
  std::vector<std::vector<std::size_t>> sent(P);  // which entry went where, in order
  for (std::size_t e = 0; e < keys.size(); ++e) {
    const std::size_t q = std::size_t(own.of(keys[e]));
    put_bytes(send[q], keys[e]);
    put_bytes(send[q], values[e]);
    sent[q].push_back(e);
  }
  std::vector<int> from;
  const std::vector<char> recv = g.exchange(send, &from);
  // The owner's side: totals per key, summed in the order received (rank order).
  std::map<long, std::array<double, K>> total;
  std::vector<long> got;
  for (std::size_t at = 0; at < recv.size();) {
    const long key = get_bytes<long>(recv, at);
    const auto v = get_bytes<std::array<double, K>>(recv, at);
    auto [it, fresh] = total.try_emplace(key, v);
    if (!fresh)
      for (int k = 0; k < K; ++k) it->second[std::size_t(k)] += v[std::size_t(k)];
    got.push_back(key);
  }
  std::vector<std::vector<char>> reply(P);
  std::size_t e = 0;
  for (std::size_t q = 0; q < P; ++q)
    for (int b = 0; b < from[q]; b += int(sizeof(long) + sizeof(std::array<double, K>))) put_bytes(reply[q], total[got[e++]]);
  const std::vector<char> back = g.exchange(reply);
  std::vector<std::array<double, K>> out(keys.size());
  std::size_t at = 0;
  for (std::size_t q = 0; q < P; ++q)
    for (std::size_t k : sent[q]) out[k] = get_bytes<std::array<double, K>>(back, at);
  return out;
}

/// Every ghost's global node, followed by what extra(buffer, ghost) appends, into the buffer of the
/// ghost's owner; sent[q] lists the ghosts (local indices) in the order they go to rank q.
template <class Extra>
void to_owners(const Sample& s, const Owners& own, std::size_t P, std::vector<std::vector<char>>& send,
               std::vector<std::vector<int>>& sent, Extra&& extra) {
  const Share& sh = s.share;
  const int n = int(s.p.size());
  send.assign(P, {});
  sent.assign(P, {});
  for (int a = sh.n_owned; a < n; ++a) {
    const long node = sh.global_node(a, n);
    const std::size_t q = std::size_t(own.of(node));
    put_bytes(send[q], node);
    extra(send[q], a);
    sent[q].push_back(a);
  }
}

/// Agrees on a label for every local component of uf: the smallest global particle node in the
/// whole cluster (kNoLabel for none), or the smallest key (key[a] for each local particle a, e.g.
/// its id: the same for a particle on every rank) when keys are given. Nodes [0, n) of uf are the
/// share's local particles, `shared` extra nodes every rank holds (the plate, the ground); own
/// routes by node. Returns the label per node (collective); `rounds`, if given, the rounds of
/// exchanges it took (one per hop of a label between ranks, plus the one that finds no change).
std::vector<long> agree_labels(UnionFind& uf, const Sample& s, const std::vector<int>& shared, const Owners& own,
                               const ProcessGroup& g, const std::vector<long>* key = nullptr, int* rounds = nullptr);

/// The owners' values of a per-owned-particle quantity for every ghost, in ghost order (collective).
std::vector<long> ghost_values(const Sample& s, const std::vector<long>& owned_value, const Owners& own,
                               const ProcessGroup& g);

}  // namespace sinter
