// The elastic bond law of the reduction stage (docs/physics.md §6) against Hooke's law for the bond cylinder,
// its breaking at the stated strength, and the Hertz contact against its closed form.
#include <gtest/gtest.h>

#include <cmath>

#include <Eigen/Geometry>

#include "models/elastic_bond.hpp"

using namespace sinter;

namespace {
const double kPi = std::acos(-1.0);
ElasticParams nio_bond(double strength = std::numeric_limits<double>::infinity()) {
  ElasticParams p;
  p.youngs_modulus = 2e9;  // docs/physics.md §6: bonds involving NiO/Ni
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
  const BondResponse r = law.respond(a, L, n, (L + u) * n);
  const double stress = 2e9 * u / L;  // 4e5 Pa
  EXPECT_NEAR(r.normal_stress, stress, 1e-6 * stress);
  EXPECT_NEAR(r.shear_stress, 0.0, 1e-6 * stress);
  const Eigen::Vector3d expect = -stress * kPi * a * a * n;
  EXPECT_LT((r.force_on_j - expect).norm(), 1e-6 * expect.norm());
  EXPECT_NEAR(r.energy, 0.5 * law.normal_stiffness(a, L) * u * u, 1e-6 * r.energy);
  // Compression pushes j away, symmetrically.
  EXPECT_LT((law.respond(a, L, n, (L - u) * n).force_on_j + expect).norm(), 1e-6 * expect.norm());
  // At the rest length along the original axis there is no force.
  EXPECT_LT(law.respond(a, L, n, L * n).force_on_j.norm(), 1e-12 * expect.norm());
}

// Shearing the centres by u across the bond: shear strain u/L, stress G u/L with G = E/(2(1+ν));
// the stretch this causes, √(L² + u²) − L, is second order in u.
TEST(ElasticBond, TangentialForceIsTheShearModulusTimesTheShearStrain) {
  const ElasticBondLaw law(nio_bond());
  const double a = 0.15e-6, L = 0.45e-6, u = 2e-10;
  const Eigen::Vector3d n(0, 0, 1), t = Eigen::Vector3d(1, 1, 0).normalized();
  const BondResponse r = law.respond(a, L, n, L * n + u * t);
  const double G = 2e9 / 2.6, stress = G * u / L;
  EXPECT_NEAR(r.shear_stress, stress, 1e-12 * stress);
  EXPECT_NEAR(r.normal_stress, 2e9 * (std::hypot(L, u) - L) / L, 1e-6 * stress);
  EXPECT_LT((r.force_on_j + stress * kPi * a * a * t).norm(), 2e-3 * stress * kPi * a * a);
  // Stiffnesses grow with the bond cross-section: k ∝ a².
  EXPECT_NEAR(law.normal_stiffness(2 * a, L) / law.normal_stiffness(a, L), 4.0, 1e-12);
}

// The tangent stiffness is the derivative of −force and the force is −∂W/∂d (central differences at
// a finite, general deformation): what Newton's quadratic convergence rests on.
TEST(ElasticBond, StiffnessAndForceAreDerivativesOfTheEnergy) {
  const ElasticBondLaw law(nio_bond());
  const double a = 0.12e-6, L = 0.4e-6;
  const Eigen::Vector3d n0 = Eigen::Vector3d(1, -2, 2) / 3.0;
  const Eigen::Vector3d d = 1.07 * L * n0 + Eigen::Vector3d(0.03e-6, 0.05e-6, -0.02e-6);
  const BondResponse r = law.respond(a, L, n0, d);
  EXPECT_LT((r.stiffness - r.stiffness.transpose()).norm(), 1e-12 * r.stiffness.norm());
  const double h = 1e-12;
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d e = Eigen::Vector3d::Zero();
    e[k] = h;
    const BondResponse p = law.respond(a, L, n0, d + e), m = law.respond(a, L, n0, d - e);
    const Eigen::Vector3d dF = -(p.force_on_j - m.force_on_j) / (2 * h);
    EXPECT_LT((dF - r.stiffness.col(k)).norm(), 1e-6 * r.stiffness.norm()) << "column " << k;
    EXPECT_NEAR(-(p.energy - m.energy) / (2 * h), r.force_on_j[k], 1e-6 * r.force_on_j.norm()) << "component " << k;
  }
  // Without bond moments the shear spring also resists a rotation of the axis by θ: |F_t| = k_t L sin θ.
  const double th = 0.01;
  const Eigen::Vector3d t = n0.cross(Eigen::Vector3d(1, 0, 0)).normalized();
  const BondResponse rot = law.respond(a, L, n0, L * (std::cos(th) * n0 + std::sin(th) * t));
  EXPECT_NEAR(rot.shear_stress * kPi * a * a, law.tangential_stiffness(a, L) * L * std::sin(th), 1e-9 * rot.shear_stress * kPi * a * a);
}

// A bond of strength σ_c breaks when the tensile or the shear stress passes σ_c, not in compression;
// an infinite strength (YSZ–YSZ in docs/physics.md §6) never breaks.
TEST(ElasticBond, BreaksAtTheStatedStrength) {
  const double sc = 1e6, a = 0.1e-6, L = 0.5e-6;
  const ElasticBondLaw law(nio_bond(sc));
  const Eigen::Vector3d n(1, 0, 0), t(0, 1, 0);
  const double u_break_n = sc * L / 2e9;             // σ = E u/L = σ_c
  const double u_break_t = sc * L / (2e9 / 2.6);     // τ = G u/L = σ_c
  EXPECT_FALSE(law.breaks(law.respond(a, L, n, (L + 0.999 * u_break_n) * n)));
  EXPECT_TRUE(law.breaks(law.respond(a, L, n, (L + 1.001 * u_break_n) * n)));
  EXPECT_FALSE(law.breaks(law.respond(a, L, n, (L - 100 * u_break_n) * n)));  // compression
  EXPECT_FALSE(law.breaks(law.respond(a, L, n, L * n + 0.999 * u_break_t * t)));
  EXPECT_TRUE(law.breaks(law.respond(a, L, n, L * n + 1.001 * u_break_t * t)));
  ElasticParams ysz;  // 220 GPa, infinite strength
  const ElasticBondLaw hard(ysz);
  EXPECT_FALSE(hard.breaks(hard.respond(a, L, n, 1.1 * L * n)));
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
  const double fe = (hertz_contact(e_star, R / 2, h + dh).energy - hertz_contact(e_star, R / 2, h - dh).energy) / (2 * dh);
  EXPECT_NEAR(fe, r.force, 1e-6 * r.force);
}
