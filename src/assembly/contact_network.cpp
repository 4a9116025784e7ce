#include "assembly/contact_network.hpp"

#include <cmath>

namespace sinter {

void ContactNetwork::add(ContactKind k, int pi, int pj, double bond_radius2, double indentation) {
  if (k == ContactKind::Pair && pj < pi) std::swap(pi, pj);
  if (i.size() == i.capacity()) reserve(grown_capacity(i.size()));  // all arrays and the keys together
  i.push_back(pi);
  j.push_back(k == ContactKind::Pair ? pj : -1);
  kind.push_back(k);
  a2.push_back(bond_radius2);
  h.push_back(indentation);
  keys_.insert(key(k, pi, pj));
  ++topology_version;
}

void ContactNetwork::reserve(std::size_t n) {
  i.reserve(n);
  j.reserve(n);
  kind.reserve(n);
  a2.reserve(n);
  h.reserve(n);
  keys_.reserve(n);
}

void ContactNetwork::truncate(std::size_t n) {
  if (n >= size()) return;
  for (std::size_t c = n; c < size(); ++c) keys_.erase(key(kind[c], i[c], kind[c] == ContactKind::Pair ? j[c] : -1));
  i.resize(n);
  j.resize(n);
  kind.resize(n);
  a2.resize(n);
  h.resize(n);
  ++topology_version;
}

void ContactNetwork::remove(const std::vector<bool>& drop) {
  std::size_t w = 0;
  for (std::size_t c = 0; c < size(); ++c) {
    if (drop[c]) continue;
    i[w] = i[c];
    j[w] = j[c];
    kind[w] = kind[c];
    a2[w] = a2[c];
    h[w] = h[c];
    ++w;
  }
  i.resize(w);
  j.resize(w);
  kind.resize(w);
  a2.resize(w);
  h.resize(w);
  rebuild_keys();
  ++topology_version;
}

void ContactNetwork::clear() {
  i.clear();
  j.clear();
  kind.clear();
  a2.clear();
  h.clear();
  keys_.clear();
  ++topology_version;
}

void ContactNetwork::rebuild_keys() {
  keys_.clear();
  for (std::size_t c = 0; c < size(); ++c) keys_.insert(key(kind[c], i[c], j[c] < 0 ? 0 : j[c]));
}

ContactGeometry pair_geometry(const Vec3& xi, double ri, const Vec3& xj, double rj) {
  ContactGeometry g;
  Vec3 d = xj - xi;
  const double dist = d.norm();
  g.n = dist > 0 ? Vec3(d / dist) : Vec3(0, 0, 1);
  g.h = ri + rj - dist;
  g.r_star = ri * rj / (ri + rj);
  return g;
}

ContactGeometry plane_geometry(ContactKind k, const Vec3& xi, double ri, double top_z) {
  ContactGeometry g;
  if (k == ContactKind::Bottom) {
    g.n = Vec3(0, 0, -1);
    g.h = ri - xi.z();
  } else {
    g.n = Vec3(0, 0, 1);
    g.h = ri - (top_z - xi.z());
  }
  g.r_star = ri;
  return g;
}

ContactGeometry contact_geometry(const Sample& s, const ContactNetwork& net, std::size_t c) {
  const int a = net.i[c];
  if (net.kind[c] == ContactKind::Pair) {
    const int b = net.j[c];
    return pair_geometry(s.p.x[a], s.p.radius[a], s.p.x[b], s.p.radius[b]);
  }
  return plane_geometry(net.kind[c], s.p.x[a], s.p.radius[a], s.box.top_z);
}

}  // namespace sinter
