// snapshot_equal A.h5 B.h5 [REL]: exit 0 if the two snapshots hold the same state bit for bit (step,
// time, plate, every particle's position and radius, every contact's pair, kind and bond radius, the
// stage metadata), 1 with the first difference otherwise; particles are matched by id (the same ids
// in another row order compare equal). Used by tests/kill_resume.sh.
// With REL > 0 the real numbers need only agree to REL: times, porosity and bond radii relatively,
// positions and the plate to REL × the mean radius, indentations to REL × the mean radius; the
// step, the particles and the set of contacts must still be the same (tests/distributed_run.sh).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <tuple>
#include <vector>

#include "io/snapshot.hpp"

using namespace sinter;

int main(int argc, char** argv) {
  if (argc != 3 && argc != 4) {
    std::fprintf(stderr, "usage: snapshot_equal A.h5 B.h5 [REL]\n");
    return 2;
  }
  const double rel = argc == 4 ? std::atof(argv[3]) : 0.0;
  Sample a, b;
  ContactNetwork na, nb;
  MaterialTable ma, mb;
  SnapshotMeta xa, xb;
  try {
    read_snapshot(argv[1], a, na, ma, xa);
    read_snapshot(argv[2], b, nb, mb, xb);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "snapshot_equal: %s\n", e.what());
    return 2;
  }
  auto differ = [](const char* what, long k) {
    std::printf("differ: %s (index %ld)\n", what, k);
    return 1;
  };
  double worst = 0.0;  // largest difference seen, in units of its tolerance
  auto within = [&](double x, double y, double scale) {
    const double d = std::abs(x - y) / (rel * scale);
    worst = std::max(worst, d);
    return d <= 1.0;
  };
  auto same = [&](double x, double y) {
    return rel > 0 ? within(x, y, std::max(std::abs(x), std::abs(y))) || x == y : std::memcmp(&x, &y, sizeof x) == 0;
  };
  auto same_length = [&](double x, double y) { return rel > 0 ? within(x, y, a.mean_radius()) : same(x, y); };
  if (a.step != b.step) return differ("step", 0);
  if (!same(a.time, b.time)) return differ("time", 0);
  if (!same_length(a.box.top_z, b.box.top_z)) return differ("plate height", 0);
  if (a.p.size() != b.p.size()) return differ("particle count", 0);
  if (a.p.id != b.p.id) {
    // The same particles in another row order (the format identifies particles by id, not by row):
    // b's rows and contacts renumbered to a's order.
    std::vector<std::pair<std::int64_t, std::size_t>> by_id(b.p.size());
    for (std::size_t k = 0; k < b.p.size(); ++k) by_id[k] = {b.p.id[k], k};
    std::sort(by_id.begin(), by_id.end());
    std::vector<std::size_t> order(a.p.size());
    std::vector<int> new_index(b.p.size());
    for (std::size_t k = 0; k < a.p.size(); ++k) {
      const auto it = std::lower_bound(by_id.begin(), by_id.end(), std::make_pair(a.p.id[k], std::size_t(0)));
      if (it == by_id.end() || it->first != a.p.id[k]) return differ("particle ids", long(k));
      order[k] = it->second;
      new_index[it->second] = int(k);
    }
    b.p.reorder(order);
    for (std::size_t c = 0; c < nb.size(); ++c) {
      nb.i[c] = new_index[std::size_t(nb.i[c])];
      if (nb.j[c] >= 0) nb.j[c] = new_index[std::size_t(nb.j[c])];
      if (nb.j[c] >= 0 && nb.j[c] < nb.i[c]) std::swap(nb.i[c], nb.j[c]);
    }
  }
  for (std::size_t k = 0; k < a.p.size(); ++k) {
    for (int c = 0; c < 3; ++c)
      if (!same_length(a.p.x[k][c], b.p.x[k][c])) return differ("position", long(k));
    if (!same(a.p.radius[k], b.p.radius[k])) return differ("radius", long(k));
    if (a.p.id[k] != b.p.id[k] || a.p.material[k] != b.p.material[k]) return differ("id or material", long(k));
  }
  if (na.size() != nb.size()) return differ("contact count", 0);
  // Bit for bit: the contacts in the same order. To a tolerance: the same set, in any order (a
  // distributed run writes them sorted by particle, a serial run in the order they formed).
  auto order = [rel](const ContactNetwork& n) {
    std::vector<std::size_t> o(n.size());
    for (std::size_t c = 0; c < o.size(); ++c) o[c] = c;
    auto key = [&n](std::size_t c) {
      const int lo = n.j[c] >= 0 ? std::min(n.i[c], n.j[c]) : n.i[c], hi = n.j[c] >= 0 ? std::max(n.i[c], n.j[c]) : -1;
      return std::make_tuple(int(n.kind[c]), lo, hi);
    };
    if (rel > 0) std::sort(o.begin(), o.end(), [&](std::size_t x, std::size_t y) { return key(x) < key(y); });
    return std::make_pair(o, key);
  };
  const auto [oa, ka] = order(na);
  const auto [ob, kb] = order(nb);
  for (std::size_t q = 0; q < na.size(); ++q) {
    const std::size_t c = oa[q], d = ob[q];
    if (rel > 0 ? ka(c) != kb(d) : (na.i[c] != nb.i[d] || na.j[c] != nb.j[d] || na.kind[c] != nb.kind[d]))
      return differ("contact pair", long(q));
    if (!same(na.a2[c], nb.a2[d])) return differ("bond radius", long(q));
    if (!same_length(na.h[c], nb.h[d])) return differ("indentation", long(q));
  }
  if (xa.stage != xb.stage || xa.stops_done != xb.stops_done || !same(xa.porosity, xb.porosity) ||
      !same(xa.dt_next, xb.dt_next))
    return differ("metadata", 0);
  std::printf("equal: step %ld, %zu particles, %zu contacts", long(a.step), a.p.size(), na.size());
  if (rel > 0) std::printf(" (largest difference %.3g of the tolerance %g)", worst, rel);
  std::printf("\n");
  return 0;
}
