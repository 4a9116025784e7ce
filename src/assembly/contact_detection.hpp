#pragma once
/// Finds touching surfaces (h > 0): particle pairs through a cell list, and particles on the planes.
#include <functional>

#include "assembly/cell_list.hpp"
#include "assembly/contact_network.hpp"

namespace sinter {

/// Reusable contact detector (keeps its cell list storage across calls).
class ContactDetector {
 public:
  /// Calls fn(kind, i, j, geometry) for every touching pair/plane contact (j = −1 for planes).
  /// Periodicity follows s.box.periodic_xy; the top plane is included if s.box.top == Plate.
  void for_each_touching(const Sample& s,
                         const std::function<void(ContactKind, int, int, const ContactGeometry&)>& fn);

 private:
  CellList cells_;
};

/// Adds every touching contact that is not yet in net; returns how many were added.
/// bond_radius2(geometry, plane) gives the initial bond radius squared of a new contact.
int add_new_contacts(const Sample& s, ContactNetwork& net, ContactDetector& det,
                     const std::function<double(const ContactGeometry&, bool)>& bond_radius2);

}  // namespace sinter
