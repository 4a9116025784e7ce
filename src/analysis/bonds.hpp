#pragma once
/// The contacts a microstructure analysis works on: particle pairs and particle–plane contacts with
/// their bond (neck) radius.
#include <vector>

#include "assembly/contact_network.hpp"
#include "core/sample.hpp"

namespace sinter {

/// One contact as the analysis sees it.
struct Bond {
  int i = 0;                        ///< particle index
  int j = -1;                       ///< second particle index, −1 for a plane contact
  ContactKind kind = ContactKind::Pair;
  double a = 0.0;                   ///< bond (neck) radius, m, at most the smaller particle radius
};

/// The bonds of a state: the snapshot's bond network when it has one (sintered states), otherwise
/// the geometric overlaps (green states), with a = radius of the circle where the two spheres (or
/// the sphere and the plane) intersect. Particles with skip[i] true are left out (skip may be empty).
std::vector<Bond> analysis_bonds(const Sample& s, const ContactNetwork& net, const std::vector<bool>& skip = {});

/// Radius of the intersection circle of spheres (ri, rj) at centre distance d; 0 if they do not overlap.
double lens_radius(double ri, double rj, double d);

/// Distance between the two planes that cut spheres ri and rj at bond radius a, their centres d
/// apart (the length of the neck cylinder of E9), clamped at 0.
double neck_length(double ri, double rj, double d, double a);

}  // namespace sinter
