#pragma once
/// A planar section through the sample, as a micrograph sees it: the disks where the plane cuts the
/// particles, with their material and coordination number.
#include <vector>

#include "analysis/bonds.hpp"
#include "core/sample.hpp"
#include "models/materials.hpp"

namespace sinter {

/// One particle cut by the section plane; (u, v) are the in-plane coordinates (m).
struct SectionDisk {
  double u = 0.0, v = 0.0, r = 0.0;  ///< centre and radius of the cut disk, m
  int material = 0;
  int coordination = 0;              ///< pair contacts of the particle
  long long id = 0;                  ///< global particle id
};

/// Cuts the sample with the plane {axis = position} (axis 0 = x, 1 = y, 2 = z). In-plane axes:
/// (x, y) for a z section, (x, z) for a y section, (y, z) for an x section. Pore formers are left out.
/// Of a share of a distributed sample (Sample::share), the disks of its own particles only.
std::vector<SectionDisk> section_disks(const Sample& s, const MaterialTable& mats, const std::vector<Bond>& bonds,
                                       int axis, double position);

}  // namespace sinter
