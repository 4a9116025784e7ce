#pragma once
// Two-body samples of the contact-law tests: two equal spheres far from every boundary, and one
// sphere on the bottom plane, each with a given initial indentation.
#include "core/sample.hpp"

namespace sinter::test {

/// Two spheres of radius r (m) with indentation h0 (m) along x, 10 r above the bottom plane,
/// materials m0 and m1, in a free-topped 10 r × 10 r box.
inline Sample two_spheres(double r, double h0, int m0 = 0, int m1 = 0) {
  Sample s;
  s.box.periodic_xy = false;
  s.box.top = TopMode::Free;
  s.box.lx = s.box.ly = 10 * r;
  s.box.top_z = 100 * r;
  s.p.add(0, Vec3(0, 0, 10 * r), r, m0, 0, 0);
  s.p.add(1, Vec3(2 * r - h0, 0, 10 * r), r, m1, 0, 0);
  return s;
}

/// One sphere of radius r (m) indenting the bottom plane by h0 (m).
inline Sample sphere_on_plane(double r, double h0) {
  Sample s;
  s.box.periodic_xy = false;
  s.box.top = TopMode::Free;
  s.box.lx = s.box.ly = 10 * r;
  s.box.top_z = 100 * r;
  s.p.add(0, Vec3(0, 0, r - h0), r, 0, 0, 0);
  return s;
}

}  // namespace sinter::test
