#pragma once
/// The contact network: who is bonded to whom (particle pairs and particle–plane bonds), with bond state.
#include <cstdint>
#include <vector>

#include "core/domain.hpp"
#include "core/sample.hpp"
#include "core/storage.hpp"

namespace sinter {

/// Kind of a bonded contact: between two particles, or between a particle and a plane.
enum class ContactKind : std::uint8_t { Pair = 0, Bottom = 1, Top = 2 };

/// Geometry of one contact: unit normal from i towards j (or the plane), indentation h (m), R* (m).
struct ContactGeometry {
  Vec3 n;
  double h = 0.0;
  double r_star = 0.0;
};

/// Bonded contacts as a structure of arrays; order is stable (new contacts are appended).
struct ContactNetwork {
  std::vector<int> i;                ///< first particle (index)
  std::vector<int> j;                ///< second particle (index), -1 for a plane contact
  std::vector<ContactKind> kind;
  std::vector<double> a2;            ///< bond radius squared, m^2
  std::vector<double> h;             ///< indentation at the last geometry update, m
  std::uint64_t topology_version = 0;  ///< changes whenever the set of contacts changes

  std::size_t size() const { return i.size(); }
  bool has(ContactKind k, int pi, int pj) const { return keys_.contains(key(k, pi, pj)); }
  void add(ContactKind k, int pi, int pj, double bond_radius2, double indentation);
  /// Makes room for n contacts (a snapshot read knows its count).
  void reserve(std::size_t n);
  /// Removes the contacts from index n on (the newest ones; undoes add()).
  void truncate(std::size_t n);
  /// Removes the contacts with drop[c] true (keeps order of the rest).
  void remove(const std::vector<bool>& drop);
  void clear();
  void rebuild_keys();

 private:
  static std::uint64_t key(ContactKind k, int pi, int pj) {
    const std::uint32_t b = k == ContactKind::Pair ? std::uint32_t(pj)
                            : k == ContactKind::Bottom ? 0xFFFFFFFEu : 0xFFFFFFFFu;
    return (std::uint64_t(std::uint32_t(pi)) << 32) | b;
  }
  FlatKeySet keys_;  // the contacts held, for has()
};

/// Geometry of contact c for a non-periodic sample (sintering).
ContactGeometry contact_geometry(const Sample& s, const ContactNetwork& net, std::size_t c);

/// Geometry of a pair or plane contact given explicitly (non-periodic).
ContactGeometry pair_geometry(const Vec3& xi, double ri, const Vec3& xj, double rj);
ContactGeometry plane_geometry(ContactKind k, const Vec3& xi, double ri, double top_z);

/// True on the one process of dom where contact c counts (sums, records): a pair where
/// Domain::counts(i, j), a plane contact with its particle's owner.
inline bool counts_contact(const Domain& dom, const ContactNetwork& net, std::size_t c) {
  return net.kind[c] == ContactKind::Pair ? dom.counts(net.i[c], net.j[c]) : dom.counts(net.i[c]);
}

}  // namespace sinter
