#include "parallel/partition.hpp"

#include <algorithm>
#include <array>
#include <cstring>
#include <limits>
#include <numeric>

#include "assembly/cell_list.hpp"
#include "core/error.hpp"

namespace sinter {

ParticleRecord record_of(const Particles& p, std::size_t a, int node) {
  return ParticleRecord{p.id[a], p.x[a].x(), p.x[a].y(), p.x[a].z(), p.radius[a], node, p.material[a], p.species[a], p.layer[a]};
}

void add_particle(Particles& p, const ParticleRecord& g) {
  p.add(g.id, Vec3(g.x, g.y, g.z), g.r, g.material, g.species, g.layer);
}

double box_distance(const Vec3& p, const double* lo, const double* hi, const double* period) {
  if (lo[0] > hi[0]) return std::numeric_limits<double>::infinity();
  double d2 = 0.0;
  for (int k = 0; k < 3; ++k) {
    double e = std::max({lo[k] - p[k], 0.0, p[k] - hi[k]});
    if (period[k] > 0)
      for (double v : {p[k] - period[k], p[k] + period[k]}) e = std::min(e, std::max({lo[k] - v, 0.0, v - hi[k]}));
    d2 += e * e;
  }
  return std::sqrt(d2);
}

namespace {
/// s holds its owned particles (the first share.n_owned; anything after them is dropped); gi, gj
/// are the contacts' ends as global nodes (gj < 0 for planes). Fetches the ghosts from their
/// owners and renumbers the contacts locally.
void rebuild_ghosts(Sample& s, ContactNetwork& net, const std::vector<int>& gi, const std::vector<int>& gj,
                    const ProcessGroup& group, double halo, const std::vector<Eigen::VectorXd*>& fields = {}) {
  Share& sh = s.share;
  const int n_own = sh.n_owned;
  const int n_before = int(s.p.size());
  std::vector<Eigen::VectorXd*> carried;  // the fields with values, 3 per local particle + 3 for the plate
  for (Eigen::VectorXd* f : fields)
    if (f && f->size() > 0) {
      SINTER_VERIFY(f->size() == 3 * Eigen::Index(n_before + 1), std::logic_error, "refresh_ghosts: a field of the wrong size");
      carried.push_back(f);
    }
  const std::size_t per = 3 * carried.size();  // values per particle
  Particles& p = s.p;
  p.resize(std::size_t(n_own));

  // Every rank's bounding box of its owned centres.
  std::vector<double> box(6);
  for (int k = 0; k < 3; ++k) {
    box[std::size_t(k)] = std::numeric_limits<double>::infinity();
    box[std::size_t(k + 3)] = -std::numeric_limits<double>::infinity();
  }
  for (int a = 0; a < n_own; ++a)
    for (int k = 0; k < 3; ++k) {
      box[std::size_t(k)] = std::min(box[std::size_t(k)], p.x[std::size_t(a)][k]);
      box[std::size_t(k + 3)] = std::max(box[std::size_t(k + 3)], p.x[std::size_t(a)][k]);
    }
  const std::vector<double> boxes = group.all_of(box);
  const bool periodic = s.box.periodic_xy;  // a green state: x and y wrap on [0, lx) x [0, ly)
  const double period[3] = {periodic ? s.box.lx : 0.0, periodic ? s.box.ly : 0.0, 0.0};
  const int P = group.size();
  std::vector<std::vector<char>> send(static_cast<std::size_t>(P)), send_values(static_cast<std::size_t>(P));
  for (int q = 0; q < P; ++q) {
    if (q == group.rank()) continue;
    const double* lo = &boxes[std::size_t(6 * q)];
    const double* hi = lo + 3;
    for (int a = 0; a < n_own; ++a) {
      const std::size_t k = std::size_t(a);
      if (box_distance(p.x[k], lo, hi, period) > halo) continue;
      put_bytes(send[std::size_t(q)], record_of(p, k, sh.owned_begin + a));
      for (Eigen::VectorXd* f : carried)
        put_bytes(send_values[std::size_t(q)], std::array<double, 3>{(*f)[3 * a], (*f)[3 * a + 1], (*f)[3 * a + 2]});
    }
  }
  const std::vector<char> recv = group.exchange(send);
  const std::vector<char> recv_values = per ? group.exchange(send_values) : std::vector<char>();
  std::vector<ParticleRecord> cand(recv.size() / sizeof(ParticleRecord));
  if (!cand.empty()) std::memcpy(cand.data(), recv.data(), cand.size() * sizeof(ParticleRecord));

  // Keep the candidates within halo of an owned centre (cells of edge halo).
  std::vector<char> keep(cand.size(), 0);
  if (!cand.empty() && n_own > 0) {
    std::vector<Vec3> pts(p.x.begin(), p.x.end());
    for (const ParticleRecord& g : cand) pts.emplace_back(g.x, g.y, g.z);
    CellList cells;
    cells.build(pts, halo, periodic, s.box.lx, s.box.ly);
    const double h2 = halo * halo;
    cells.for_each_pair(pts, [&](int a, int b, const Vec3& d) {
      if ((a < n_own) == (b < n_own) || d.squaredNorm() > h2) return;
      keep[std::size_t(std::max(a, b) - n_own)] = 1;
    });
  }
  // The other ends of the contacts must be ghosts whatever their distance.
  std::vector<int> needed;
  for (std::size_t c = 0; c < gi.size(); ++c)
    for (int g : {gi[c], gj[c]})
      if (g >= 0 && g < sh.n_global && (g < sh.owned_begin || g >= sh.owned_begin + n_own)) needed.push_back(g);
  std::sort(needed.begin(), needed.end());
  needed.erase(std::unique(needed.begin(), needed.end()), needed.end());
  std::vector<std::size_t> order;
  for (std::size_t k = 0; k < cand.size(); ++k)
    if (keep[k] || std::binary_search(needed.begin(), needed.end(), cand[k].node)) order.push_back(k);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return cand[a].node < cand[b].node; });
  sh.ghost_node.clear();
  for (std::size_t k : order) {
    add_particle(p, cand[k]);
    sh.ghost_node.push_back(cand[k].node);
  }
  const int n_after = int(p.size());
  for (std::size_t f = 0; f < carried.size(); ++f) {
    Eigen::VectorXd& v = *carried[f];
    Eigen::VectorXd w(3 * (n_after + 1));
    w.head(3 * n_own) = v.head(3 * n_own);
    for (std::size_t q = 0; q < order.size(); ++q)
      std::memcpy(w.data() + 3 * (n_own + Eigen::Index(q)),
                  recv_values.data() + (order[q] * per + 3 * f) * sizeof(double), 3 * sizeof(double));
    w.tail(3) = v.tail(3);
    v.swap(w);
  }
  for (int g : needed)
    SINTER_VERIFY(std::binary_search(sh.ghost_node.begin(), sh.ghost_node.end(), g), std::logic_error,
                  "distributed state: particle node " << g << " of a contact was not sent by its owner (halo " << halo
                                                      << " m too small?)");
  // The contacts in local indices.
  for (std::size_t c = 0; c < gi.size(); ++c) {
    net.i[c] = sh.local_of(gi[c], n_after);
    net.j[c] = gj[c] >= 0 ? sh.local_of(gj[c], n_after) : -1;
    if (net.j[c] >= 0 && net.j[c] < net.i[c]) std::swap(net.i[c], net.j[c]);  // as ContactNetwork::add orders a pair
  }
  net.rebuild_keys();
  ++net.topology_version;
}

/// The contacts' ends as global nodes.
void global_ends(const Sample& s, const ContactNetwork& net, std::vector<int>& gi, std::vector<int>& gj) {
  const int n = int(s.p.size());
  gi.resize(net.size());
  gj.resize(net.size());
  for (std::size_t c = 0; c < net.size(); ++c) {
    gi[c] = s.share.global_node(net.i[c], n);
    gj[c] = net.kind[c] == ContactKind::Pair ? s.share.global_node(net.j[c], n) : -1;
  }
}
}  // namespace

Particles spatial_part(const Particles& mine, double cell, const ProcessGroup& group, int& owned_begin, int& n_whole) {
  const std::size_t n = mine.size();
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
  for (const Vec3& x : mine.x) lo = lo.cwiseMin(x);
  for (int k = 0; k < 3; ++k) lo[k] = group.min(lo[k]);
  n_whole = int(group.sum(long(n)));
  // This rank's particles by (key, id).
  struct Entry {
    std::uint64_t key;
    std::int64_t id;
    bool operator<(const Entry& o) const { return key != o.key ? key < o.key : id < o.id; }
  };
  std::vector<Entry> entries(n);
  for (std::size_t a = 0; a < n; ++a) entries[a] = {spatial_key(mine.x[a], lo, cell), mine.id[a]};
  std::vector<std::size_t> by_key(n);
  std::iota(by_key.begin(), by_key.end(), std::size_t(0));
  std::sort(by_key.begin(), by_key.end(), [&](std::size_t a, std::size_t b) { return entries[a] < entries[b]; });
  const int P = group.size();
  // 1. Splitters from 8 regular samples of every rank; each particle to the rank of its bucket.
  std::vector<std::int64_t> samples;
  for (int k = 0; k < 8 && n > 0; ++k) {
    const Entry& e = entries[by_key[n * std::size_t(2 * k + 1) / 16]];
    samples.push_back(std::int64_t(e.key ^ (std::uint64_t(1) << 63)));  // order-preserving as signed
    samples.push_back(e.id);
  }
  const std::vector<std::int64_t> all = group.all_of(samples);
  std::vector<Entry> pool(all.size() / 2);
  for (std::size_t k = 0; k < pool.size(); ++k)
    pool[k] = {std::uint64_t(all[2 * k]) ^ (std::uint64_t(1) << 63), all[2 * k + 1]};
  std::sort(pool.begin(), pool.end());
  std::vector<Entry> split;
  for (int q = 1; q < P && !pool.empty(); ++q) split.push_back(pool[pool.size() * std::size_t(q) / std::size_t(P)]);
  std::vector<std::vector<char>> out(static_cast<std::size_t>(P));
  for (std::size_t a : by_key) {
    const int q = int(std::upper_bound(split.begin(), split.end(), entries[a]) - split.begin());
    put_bytes(out[std::size_t(q)], std::int64_t(entries[a].key ^ (std::uint64_t(1) << 63)));
    put_bytes(out[std::size_t(q)], record_of(mine, a));
  }
  Particles bucket;
  std::vector<Entry> bucket_keys;
  {
    const std::vector<char> got = group.exchange(out);
    for (std::size_t at = 0; at < got.size();) {
      const auto key = std::uint64_t(get_bytes<std::int64_t>(got, at)) ^ (std::uint64_t(1) << 63);
      const auto g = get_bytes<ParticleRecord>(got, at);
      add_particle(bucket, g);
      bucket_keys.push_back({key, g.id});
    }
  }
  // 2. The bucket in order; its place in the whole order; each particle to the owner of its place.
  std::vector<std::size_t> order(bucket.size());
  std::iota(order.begin(), order.end(), std::size_t(0));
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return bucket_keys[a] < bucket_keys[b]; });
  const long first = group.exclusive_sum(long(bucket.size()));
  for (auto& o : out) o.clear();
  for (std::size_t k = 0; k < order.size(); ++k) {
    const long place = first + long(k);
    std::vector<char>& to = out[std::size_t(group.owner_of_node(int(place), n_whole + 1))];
    put_bytes(to, place);
    put_bytes(to, record_of(bucket, order[k]));
  }
  const std::vector<char> got = group.exchange(out);
  Particles own;
  owned_begin = group.owned_particles(n_whole).begin;
  long expect = owned_begin;
  for (std::size_t at = 0; at < got.size();) {
    const long place = get_bytes<long>(got, at);
    SINTER_VERIFY(place == expect++, std::logic_error, "spatial_part: particle " << place << " out of order");
    add_particle(own, get_bytes<ParticleRecord>(got, at));
  }
  SINTER_VERIFY(expect == group.owned_particles(n_whole).end, std::logic_error, "spatial_part: particles missing");
  return own;
}

double whole_mean_radius(double own_sum, long n_global, const ProcessGroup& group) {
  if (n_global <= 0) return 0.0;
  double sum = 0.0;
  for (double v : group.all_of(std::vector<double>{own_sum})) sum += v;
  return sum / double(n_global);
}

void set_whole_radii(Sample& s, const ProcessGroup& group) {
  double sum = 0.0, largest = 0.0;
  for (int a = 0; a < s.share.n_owned; ++a) {
    sum += s.p.radius[std::size_t(a)];
    largest = std::max(largest, s.p.radius[std::size_t(a)]);
  }
  s.share.mean_radius = whole_mean_radius(sum, s.share.n_global, group);
  s.share.max_radius = group.max(largest);
}

void owned_part(const Sample& whole, const ContactNetwork& whole_net, const ProcessGroup& group, Sample& owned,
                ContactNetwork& ends) {
  const int N = int(whole.p.size());
  const NodeRange own = group.owned_particles(N);
  owned.box = whole.box;
  owned.time = whole.time;
  owned.step = whole.step;
  owned.p = Particles{};
  for (int a = own.begin; a < own.end; ++a) {
    const std::size_t k = std::size_t(a);
    owned.p.add(whole.p.id[k], whole.p.x[k], whole.p.radius[k], whole.p.material[k], whole.p.species[k],
                whole.p.layer[k]);
  }
  owned.share = Share{true, N, own.begin, own.size(), {}, 0.0, 0.0};
  set_whole_radii(owned, group);
  ends.clear();
  for (std::size_t c = 0; c < whole_net.size(); ++c) {
    const int i = whole_net.i[c], j = whole_net.kind[c] == ContactKind::Pair ? whole_net.j[c] : -1;
    if (!own.contains(i) && !(j >= 0 && own.contains(j))) continue;
    ends.i.push_back(i);
    ends.j.push_back(j);
    ends.kind.push_back(whole_net.kind[c]);
    ends.a2.push_back(whole_net.a2[c]);
    ends.h.push_back(whole_net.h[c]);
  }
}

void complete_share(Sample& s, ContactNetwork& net, const ProcessGroup& group, double halo) {
  SINTER_VERIFY(s.share.active && int(s.p.size()) == s.share.n_owned, std::logic_error,
                "complete_share: a share of owned particles only expected");
  const std::vector<int> gi = net.i, gj = net.j;
  rebuild_ghosts(s, net, gi, gj, group, halo);
  sort_contacts_globally(s, net);  // the order a share has after every stop
}

void make_share(const Sample& whole, const ContactNetwork& whole_net, const ProcessGroup& group, double halo,
                Sample& local, ContactNetwork& net) {
  if (group.serial()) {
    local = whole;
    local.share = Share{};
    net = whole_net;
    return;
  }
  owned_part(whole, whole_net, group, local, net);
  complete_share(local, net, group, halo);
}

void refresh_ghosts(Sample& s, ContactNetwork& net, const ProcessGroup& group, double halo,
                    const std::vector<Eigen::VectorXd*>& fields) {
  if (!s.share.active) return;
  std::vector<int> gi, gj;
  global_ends(s, net, gi, gj);
  rebuild_ghosts(s, net, gi, gj, group, halo, fields);
}

void share_product(const ContactOperator& op, const Sample& s, const Eigen::VectorXd& v, Eigen::VectorXd& xo,
                   Eigen::VectorXd& yo) {
  const int n = int(s.p.size()), own = s.share.n_owned, op_own = op.owned_dofs() / 3;
  xo.resize(op.n_dofs());
  yo.resize(op.n_dofs());
  for (int k = 0; k < op_own; ++k) xo.segment<3>(3 * k) = v.segment<3>(3 * (k < own ? k : n));
  for (std::size_t k = 0; k < op.ghosts().size(); ++k)
    xo.segment<3>(3 * (op_own + Eigen::Index(k))) = v.segment<3>(3 * s.share.local_of(op.ghosts()[k], n));
  op.multiply(xo.data(), yo.data(), false);
}

void sort_contacts_globally(const Sample& s, ContactNetwork& net) {
  if (!s.share.active) return;
  std::vector<int> gi, gj;
  global_ends(s, net, gi, gj);
  std::vector<std::size_t> order(net.size());
  std::iota(order.begin(), order.end(), std::size_t(0));
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    if (gi[a] != gi[b]) return gi[a] < gi[b];
    if (gj[a] != gj[b]) return gj[a] < gj[b];
    return net.kind[a] < net.kind[b];
  });
  auto permute = [&order](auto& v) {
    auto w = v;
    for (std::size_t k = 0; k < order.size(); ++k) w[k] = v[order[k]];
    v.swap(w);
  };
  permute(net.i);
  permute(net.j);
  permute(net.kind);
  permute(net.a2);
  permute(net.h);
  net.rebuild_keys();
  ++net.topology_version;
}

void GhostExchange::prepare(const Sample& s, const ProcessGroup& group) {
  const Share& sh = s.share;
  const int n = int(s.p.size());
  const bool same = n == n_local_ && sh.ghost_node == ghosts_;
  if (group.all_true(same)) return;
  ghosts_ = sh.ghost_node;
  n_local_ = n;
  const int P = group.size(), last = P - 1;
  // Each ghost from its owner (ranks own increasing ranges: the ghosts go out grouped by owner, in
  // order), then the plate from the last rank.
  std::vector<std::vector<char>> ask(static_cast<std::size_t>(P));
  recv_local_.clear();
  for (std::size_t k = 0; k < ghosts_.size(); ++k) {
    put_bytes(ask[std::size_t(group.owner_of_node(ghosts_[k], sh.n_global + 1))], ghosts_[k]);
    recv_local_.push_back(sh.n_owned + int(k));
  }
  if (group.rank() != last) {
    put_bytes(ask[std::size_t(last)], sh.n_global);  // the plate
    recv_local_.push_back(n);
  }
  std::vector<int> from;
  const std::vector<char> asked = group.exchange(ask, &from);
  send_.assign(std::size_t(P), {});
  std::size_t at = 0;
  for (int q = 0; q < P; ++q)
    for (int b = 0; b < from[std::size_t(q)]; b += int(sizeof(int))) {
      const int g = get_bytes<int>(asked, at);
      send_[std::size_t(q)].push_back(g == sh.n_global ? n : g - sh.owned_begin);
    }
}

void GhostExchange::fill(Eigen::VectorXd& v, const ProcessGroup& group) const {
  std::vector<std::vector<char>> out(send_.size());
  for (std::size_t q = 0; q < send_.size(); ++q) {
    out[q].resize(send_[q].size() * 3 * sizeof(double));
    for (std::size_t k = 0; k < send_[q].size(); ++k)
      std::memcpy(out[q].data() + k * 3 * sizeof(double), v.data() + 3 * Eigen::Index(send_[q][k]), 3 * sizeof(double));
  }
  const std::vector<char> got = group.exchange(out);
  for (std::size_t k = 0; k < recv_local_.size(); ++k)
    std::memcpy(v.data() + 3 * Eigen::Index(recv_local_[k]), got.data() + k * 3 * sizeof(double), 3 * sizeof(double));
}

long whole_particles(const Sample& s, const ProcessGroup& group) {
  return s.share.active ? group.sum(long(s.share.n_owned)) : long(s.p.size());
}

long whole_pair_contacts(const Sample& s, const ContactNetwork& net, const ProcessGroup& group) {
  long n = 0;
  for (std::size_t c = 0; c < net.size(); ++c)
    if (net.kind[c] == ContactKind::Pair && counts_here(s, net, c)) ++n;
  return s.share.active ? group.sum(n) : n;
}

long whole_contacts(const Sample& s, const ContactNetwork& net, const ProcessGroup& group) {
  long n = 0;
  for (std::size_t c = 0; c < net.size(); ++c)
    if (counts_here(s, net, c)) ++n;
  return s.share.active ? group.sum(n) : n;
}

}  // namespace sinter
