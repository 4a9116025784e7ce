#pragma once
/// Finds touching surfaces (h > 0): particle pairs through a cell list, and particles on the planes.
#include <functional>

#include "assembly/cell_list.hpp"
#include "assembly/contact_network.hpp"
#include "core/process_group.hpp"

namespace sinter {

/// Reusable contact detector (keeps its cell list storage across calls).
class ContactDetector {
 public:
  /// Calls fn(kind, i, j, geometry) for every touching pair/plane contact (j = −1 for planes): all
  /// pairs first, then the plane contacts by particle. Periodicity follows s.box.periodic_xy; the
  /// top plane is included if s.box.top == Plate. On a group of several processes each calls fn
  /// for its part only (the pairs of a range of cells, the planes of its particles), in the order
  /// the serial enumeration has them; rank by rank, the parts are the serial enumeration.
  void for_each_touching(const Sample& s,
                         const std::function<void(ContactKind, int, int, const ContactGeometry&)>& fn,
                         const ProcessGroup& group = ProcessGroup());

 private:
  CellList cells_;
};

/// Adds every touching contact that is not yet in net; returns how many were added.
/// bond_radius2(geometry, plane) gives the initial bond radius squared of a new contact. On a group
/// of several processes (each holding the whole state) the search is split over them and the new
/// contacts are shared, so every rank's net gets the serial additions in the serial order (collective).
int add_new_contacts(const Sample& s, ContactNetwork& net, ContactDetector& det,
                     const std::function<double(const ContactGeometry&, bool)>& bond_radius2,
                     const ProcessGroup& group = ProcessGroup());

}  // namespace sinter
