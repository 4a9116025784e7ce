// snapshot_equal A.h5 B.h5: exit 0 if the two snapshots hold the same state bit for bit (step, time,
// plate, every particle's position and radius, every contact's pair, kind and bond radius, the
// stage metadata), 1 with the first difference otherwise. Used by tests/kill_resume.sh.
#include <cstdio>
#include <cstring>

#include "io/snapshot.hpp"

using namespace sinter;

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: snapshot_equal A.h5 B.h5\n");
    return 2;
  }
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
  auto same = [](double x, double y) { return std::memcmp(&x, &y, sizeof x) == 0; };
  if (a.step != b.step) return differ("step", 0);
  if (!same(a.time, b.time)) return differ("time", 0);
  if (!same(a.box.top_z, b.box.top_z)) return differ("plate height", 0);
  if (a.p.size() != b.p.size()) return differ("particle count", 0);
  for (std::size_t k = 0; k < a.p.size(); ++k) {
    for (int c = 0; c < 3; ++c)
      if (!same(a.p.x[k][c], b.p.x[k][c])) return differ("position", long(k));
    if (!same(a.p.radius[k], b.p.radius[k])) return differ("radius", long(k));
    if (a.p.id[k] != b.p.id[k] || a.p.material[k] != b.p.material[k]) return differ("id or material", long(k));
  }
  if (na.size() != nb.size()) return differ("contact count", 0);
  for (std::size_t c = 0; c < na.size(); ++c) {
    if (na.i[c] != nb.i[c] || na.j[c] != nb.j[c] || na.kind[c] != nb.kind[c]) return differ("contact pair", long(c));
    if (!same(na.a2[c], nb.a2[c])) return differ("bond radius", long(c));
    if (!same(na.h[c], nb.h[c])) return differ("indentation", long(c));
  }
  if (xa.stage != xb.stage || xa.stops_done != xb.stops_done || !same(xa.porosity, xb.porosity) ||
      !same(xa.dt_next, xb.dt_next))
    return differ("metadata", 0);
  std::printf("equal: step %ld, %zu particles, %zu contacts\n", long(a.step), a.p.size(), na.size());
  return 0;
}
