// The elastic bond law of the reduction stage (SPEC §6) against Hooke's law for the bond cylinder,
// its breaking at the stated strength, and the Hertz contact against its closed form.
#include <gtest/gtest.h>

#include <cmath>

#include "models/elastic_bond.hpp"

using namespace sinter;

namespace {
const double kPi = std::acos(-1.0);
ElasticParams nio_bond(double strength = std::numeric_limits<double>::infinity()) {
  ElasticParams p;
  p.youngs_modulus = 2e9;  // SPEC §6: bonds involving NiO/Ni
  p.poisson = 0.3;
  p.strength = strength;
  return p;
}
}  // namespace

// Pulling the two centres apart by u along the bond: axial strain u/L, stress E u/L (Hooke), force
// stress × π a², pulling j back towards i.
TEST(ElasticBond, NormalForceIsHookeForTheBondCylinder) {
  const ElasticBondLaw law(nio_bond());
  const double a = 0.1e-6, L = 0.5e-6, u = 1e-10;
  const Eigen::Vector3d n = Eigen::Vector3d(1, 2, 2) / 3.0;
  const BondResponse r = law.respond(a, L, n, u * n);
  const double stress = 2e9 * u / L;  // 4e5 Pa
  EXPECT_NEAR(r.normal_stress, stress, 1e-9 * stress);
  EXPECT_NEAR(r.shear_stress, 0.0, 1e-9 * stress);
  const Eigen::Vector3d expect = -stress * kPi * a * a * n;
  EXPECT_LT((r.force_on_j - expect).norm(), 1e-12 * expect.norm());
  // Compression pushes j away, symmetrically.
  EXPECT_LT((law.respond(a, L, n, -u * n).force_on_j + expect).norm(), 1e-12 * expect.norm());
}

// Shearing the centres by u across the bond: shear strain u/L, stress G u/L with G = E/(2(1+ν)).
TEST(ElasticBond, TangentialForceIsTheShearModulusTimesTheShearStrain) {
  const ElasticBondLaw law(nio_bond());
  const double a = 0.15e-6, L = 0.45e-6, u = 2e-10;
  const Eigen::Vector3d n(0, 0, 1), t = Eigen::Vector3d(1, 1, 0).normalized();
  const BondResponse r = law.respond(a, L, n, u * t);
  const double G = 2e9 / 2.6, stress = G * u / L;
  EXPECT_NEAR(r.shear_stress, stress, 1e-9 * stress);
  EXPECT_NEAR(r.normal_stress, 0.0, 1e-9 * stress);
  EXPECT_LT((r.force_on_j + stress * kPi * a * a * t).norm(), 1e-12 * stress * kPi * a * a);
  // Any displacement: F = −K u with K symmetric, and the normal and shear parts superpose.
  const Eigen::Vector3d w(3e-11, -1e-11, 5e-11);
  const BondResponse m = law.respond(a, L, n, w);
  EXPECT_LT((m.stiffness - m.stiffness.transpose()).norm(), 1e-12 * m.stiffness.norm());
  const Eigen::Vector3d parts = law.respond(a, L, n, w.dot(n) * n).force_on_j + law.respond(a, L, n, w - w.dot(n) * n).force_on_j;
  EXPECT_LT((m.force_on_j - parts).norm(), 1e-12 * parts.norm());
  // Stiffnesses grow with the bond cross-section: k ∝ a².
  EXPECT_NEAR(law.normal_stiffness(2 * a, L) / law.normal_stiffness(a, L), 4.0, 1e-12);
}

// A bond of strength σ_c breaks when the tensile or the shear stress passes σ_c, not in compression;
// an infinite strength (YSZ–YSZ in SPEC §6) never breaks.
TEST(ElasticBond, BreaksAtTheStatedStrength) {
  const double sc = 1e6, a = 0.1e-6, L = 0.5e-6;
  const ElasticBondLaw law(nio_bond(sc));
  const Eigen::Vector3d n(1, 0, 0), t(0, 1, 0);
  const double u_break_n = sc * L / 2e9;             // σ = E u/L = σ_c
  const double u_break_t = sc * L / (2e9 / 2.6);     // τ = G u/L = σ_c
  EXPECT_FALSE(law.breaks(law.respond(a, L, n, 0.999 * u_break_n * n)));
  EXPECT_TRUE(law.breaks(law.respond(a, L, n, 1.001 * u_break_n * n)));
  EXPECT_FALSE(law.breaks(law.respond(a, L, n, -100 * u_break_n * n)));  // compression
  EXPECT_FALSE(law.breaks(law.respond(a, L, n, 0.999 * u_break_t * t)));
  EXPECT_TRUE(law.breaks(law.respond(a, L, n, 1.001 * u_break_t * t)));
  ElasticParams ysz;  // 220 GPa, infinite strength
  const ElasticBondLaw hard(ysz);
  EXPECT_FALSE(hard.breaks(hard.respond(a, L, n, 0.1 * L * n)));
}

// Hertz: two equal spheres of radius R, overlap h: F = (4/3) E* √(R/2) h^{3/2} with
// E* = E/(2(1−ν²)); its derivative against a central difference; no force without overlap.
TEST(ElasticBond, HertzContactMatchesTheClosedForm) {
  ElasticParams p;
  p.youngs_modulus = 200e9;
  p.poisson = 0.31;
  const double e_star = hertz_modulus(p, p), R = 0.25e-6, h = 2e-9;
  EXPECT_NEAR(e_star, 200e9 / (2 * (1 - 0.31 * 0.31)), 1e-3);
  const HertzResponse r = hertz_contact(e_star, R / 2, h);
  EXPECT_NEAR(r.force, 4.0 / 3.0 * e_star * std::sqrt(R / 2) * std::pow(h, 1.5), 1e-12 * r.force);
  const double dh = 1e-13;
  const double fd = (hertz_contact(e_star, R / 2, h + dh).force - hertz_contact(e_star, R / 2, h - dh).force) / (2 * dh);
  EXPECT_NEAR(r.stiffness, fd, 1e-6 * r.stiffness);
  EXPECT_EQ(hertz_contact(e_star, R / 2, -1e-9).force, 0.0);
}
