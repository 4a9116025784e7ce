#pragma once
/// Elastic bonds and unilateral elastic contacts for the reduction stage (docs/physics.md §6): force,
/// tangent stiffness and breaking of one bond as functions of its radius and relative displacement.
///
/// A bond of radius a between particles i and j is an elastic cylinder of cross-section A = π a²
/// and rest length L (the centre distance at which it carries no force), with Young's modulus E and
/// Poisson's ratio ν (the bonded-particle model of Potyondy & Cundall, Int. J. Rock Mech. Min. Sci.
/// 41 (2004) 1329, without bond moments since particles here carry no rotations):
///   normal stiffness      k_n = E A / L                      (N/m, axial stiffness of the cylinder)
///   tangential stiffness  k_t = G A / L,  G = E / (2(1 + ν)) (N/m, its shear stiffness)
/// The bond keeps the axis n0 it had when it was made. For the current centre vector d = x_j − x_i
/// (length ℓ, direction n) its elastic energy is
///   W = ½ k_n (ℓ − L)² + ½ k_t |P0 d|²,   P0 = I − n0 n0ᵀ,
/// so the force on j is F = −k_n (ℓ − L) n − k_t P0 d (tension pulls j back when ℓ > L; the shear
/// part resists motion of j across the original axis) and the tangent stiffness is
///   H = ∂²W/∂d² = k_n n nᵀ + k_n (ℓ − L)/ℓ (I − n nᵀ) + k_t P0.
/// For small displacements u = d − L n0 this is Hooke's law F = −(k_n n0 n0ᵀ + k_t P0) u.
/// Breaking (ElasticBondLaw::breaks): the tensile stress σ = k_n (ℓ − L)/A = E (ℓ − L)/L or the
/// shear stress τ = k_t |P0 d|/A exceeds the strength; compression never breaks a bond, and an
/// infinite strength makes it unbreakable.
///
/// A unilateral contact (particles that touch during reduction) is a Hertz contact: force
/// (4/3) E* √R* h^{3/2} for an overlap h > 0, none otherwise, energy (8/15) E* √R* h^{5/2}, with
/// 1/E* = (1−ν_i²)/E_i + (1−ν_j²)/E_j.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "models/contact_law.hpp"
#include "models/law_params.hpp"

namespace sinter {

/// Force on j, energy and the 3×3 tangent stiffness of one elastic bond (see the file comment).
struct BondResponse {
  Eigen::Vector3d force_on_j = Eigen::Vector3d::Zero();  ///< N
  Eigen::Matrix3d stiffness = Eigen::Matrix3d::Zero();   ///< H = ∂(−force_on_j)/∂d, N/m (symmetric)
  double energy = 0.0;          ///< W, J
  double normal_stress = 0.0;   ///< Pa, tension positive
  double shear_stress = 0.0;    ///< Pa
};

/// What the elastic bond law is given for one bond: its radius and reference state besides the
/// contact's geometry (the bond keeps its radius; grow() leaves it).
struct ElasticBondInput : ContactInput {
  double a = 0.0;                                 ///< bond radius, m
  double length = 0.0;                            ///< rest length L, m
  Eigen::Vector3d n0 = Eigen::Vector3d::UnitZ();  ///< axis when the bond was made (unit, i → j)
  Eigen::Vector3d d = Eigen::Vector3d::Zero();    ///< current centre vector x_j − x_i, m
};

/// The elastic bond law: stiffnesses from the bond radius, force from the relative displacement;
/// a contact law (contact_law.hpp) whose block is the tangent stiffness H.
class ElasticBondLaw {
 public:
  using Params = ElasticParams;
  using Input = ElasticBondInput;
  explicit ElasticBondLaw(const ElasticParams& p) : p_(p) {}
  /// k_n = E π a² / L (N/m) for bond radius a (m) and bond length L (m).
  double normal_stiffness(double a, double length) const;
  /// k_t = E/(2(1+ν)) π a² / L (N/m).
  double tangential_stiffness(double a, double length) const;
  /// Response of a bond of radius a (m), rest length L (m) and original axis n0 (unit vector, from
  /// i to j) to the current centre vector d = x_j − x_i (m).
  BondResponse respond(double a, double length, const Eigen::Vector3d& n0, const Eigen::Vector3d& d) const;
  /// Contact law: H as the block, the force on i (−force_on_j) and the energy.
  ContactResponse respond(const ElasticBondInput& in) const {
    const BondResponse b = respond(in.a, in.length, in.n0, in.d);
    ContactResponse r;
    r.C = b.stiffness;
    r.f = -b.force_on_j;
    r.energy = b.energy;
    return r;
  }
  /// Contact law: the bond keeps its radius (the reducer scales it as particles shrink).
  double grow(const ElasticBondInput& in, double) const { return in.a2; }
  /// Contact law: a static law has no step error.
  double step_error(const ElasticBondInput&, double, double) const { return 0.0; }
  /// Contact law: the rest length, the scale of the bond's stretch.
  double indentation_scale(const ElasticBondInput& in, double floor) const {
    return std::max(in.length, floor * in.r_star);
  }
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
  double force = 0.0;      ///< N
  double stiffness = 0.0;  ///< dF/dh, N/m
  double energy = 0.0;     ///< (8/15) E* √R* h^{5/2}, J
};
HertzResponse hertz_contact(double e_star, double r_star, double overlap);

/// The Hertz contact as a contact law: stiffness dF/dh along n, repulsion on i. The compressive
/// geometric term −F/ℓ (I − n nᵀ) is left out of the block (it would make it indefinite).
class HertzLaw {
 public:
  using Params = double;  ///< the effective modulus E* (Pa) of the pair
  using Input = ContactInput;
  HertzLaw() = default;
  explicit HertzLaw(double e_star) : e_star_(e_star) {}
  ContactResponse respond(const ContactInput& in) const {
    ContactResponse r;
    if (in.h <= 0.0) return r;
    const HertzResponse hz = hertz_contact(e_star_, in.r_star, in.h);
    r.C = hz.stiffness * (in.n * in.n.transpose());
    r.f = -hz.force * in.n;  // pushes i away from j
    r.energy = hz.energy;
    r.scale = hz.force;
    r.bound = hz.stiffness;
    return r;
  }
  /// Contact law: a unilateral contact has no bond to grow.
  double grow(const ContactInput& in, double) const { return in.a2; }
  double step_error(const ContactInput&, double, double) const { return 0.0; }
  /// Contact law: the overlap itself.
  double indentation_scale(const ContactInput& in, double floor) const {
    return std::max(in.h, floor * in.r_star);
  }
  double e_star() const { return e_star_; }

 private:
  double e_star_ = 0.0;
};

static_assert(is_contact_law<ElasticBondLaw>::value, "ElasticBondLaw is a contact law");
static_assert(is_contact_law<HertzLaw>::value, "HertzLaw is a contact law");

}  // namespace sinter
