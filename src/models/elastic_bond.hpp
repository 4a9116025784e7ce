#pragma once
/// Elastic bonds and unilateral elastic contacts for the reduction stage (SPEC §6): force,
/// tangent stiffness and breaking of one bond as functions of its radius and relative displacement.
///
/// A bond of radius a between particles i and j is an elastic cylinder of cross-section A = π a²
/// spanning the centre distance L (its length when bonded), with Young's modulus E and Poisson's
/// ratio ν (the bonded-particle model of Potyondy & Cundall, Int. J. Rock Mech. Min. Sci. 41 (2004)
/// 1329, without bond moments since particles here carry no rotations):
///   normal stiffness      k_n = E A / L                      (N/m, axial stiffness of the cylinder)
///   tangential stiffness  k_t = G A / L,  G = E / (2(1 + ν)) (N/m, its shear stiffness)
/// For a relative displacement u = u_j − u_i of the two centres since bonding and the bond axis n
/// (unit, from i to j), the force on j is F = −(k_n n nᵀ + k_t (I − n nᵀ)) u: tension when the
/// centres separate (u·n > 0). Breaking (ElasticBondLaw::breaks): the tensile stress
/// σ = k_n (u·n)/A or the shear stress τ = k_t |u − (u·n) n|/A exceeds the strength; compression
/// never breaks a bond, and an infinite strength makes it unbreakable.
///
/// A unilateral contact (particles that touch during reduction) is a Hertz contact: force
/// (4/3) E* √R* h^{3/2} for an overlap h > 0, none otherwise, with 1/E* = (1−ν_i²)/E_i + (1−ν_j²)/E_j.
#include <Eigen/Core>
#include <limits>

namespace sinter {

/// Elastic constants and strength of a bond or contact material pair.
struct ElasticParams {
  double youngs_modulus = 220e9;  ///< E, Pa
  double poisson = 0.3;           ///< ν
  double strength = std::numeric_limits<double>::infinity();  ///< tensile and shear strength, Pa
};

/// Force on j and the 3×3 stiffness of one elastic bond (see the file comment).
struct BondResponse {
  Eigen::Vector3d force_on_j = Eigen::Vector3d::Zero();  ///< N
  Eigen::Matrix3d stiffness = Eigen::Matrix3d::Zero();   ///< ∂(−force_on_j)/∂u, N/m (symmetric)
  double normal_stress = 0.0;   ///< Pa, tension positive
  double shear_stress = 0.0;    ///< Pa
};

/// The elastic bond law: stiffnesses from the bond radius, force from the relative displacement.
class ElasticBondLaw {
 public:
  explicit ElasticBondLaw(const ElasticParams& p) : p_(p) {}
  /// k_n = E π a² / L (N/m) for bond radius a (m) and bond length L (m).
  double normal_stiffness(double a, double length) const;
  /// k_t = E/(2(1+ν)) π a² / L (N/m).
  double tangential_stiffness(double a, double length) const;
  /// Response to the relative displacement u (m) of j against i, bond axis n (unit vector).
  BondResponse respond(double a, double length, const Eigen::Vector3d& n, const Eigen::Vector3d& u) const;
  /// True when the bond's tensile or shear stress exceeds the strength.
  bool breaks(const BondResponse& r) const {
    return r.normal_stress > p_.strength || r.shear_stress > p_.strength;
  }
  const ElasticParams& params() const { return p_; }

 private:
  ElasticParams p_;
};

/// Effective modulus E* (Pa) of a Hertz contact between two materials.
double hertz_modulus(const ElasticParams& a, const ElasticParams& b);

/// Hertz normal force (N, repulsive, ≥ 0) and its derivative dF/dh (N/m) for overlap h (m) and R* (m).
struct HertzResponse {
  double force = 0.0;
  double stiffness = 0.0;
};
HertzResponse hertz_contact(double e_star, double r_star, double overlap);

}  // namespace sinter
