#pragma once
/// Frenkel viscous sintering of a glass phase, registry keyword "frenkel" (docs/case-file.md).
///
/// A glass flows as a Newtonian liquid of shear viscosity η_v, so the resistance of a neck to
/// approach does not depend on the neck's size: N = c_n dh/dt − f_s with c_n = 3π η_v R* and the
/// sintering pull f_s = (9/4) π R* γs of E2; the bond grows by Coble's rule E4 (a² = a₀² + 4R* Δh).
/// A force-free contact then approaches at dh/dt = f_s/c_n = 3γs/(4η_v), and from a = 0 its neck
/// follows a² = 3 γs R* t / η_v: for two equal spheres (R* = R/2) Frenkel's law
/// x²/R² = 3γs t/(2 η_v R) exactly; a sphere on a plane the same with R* = R. The tangential
/// viscosity is c_t = η c_n with E3's η (eta between particles, eta_plane on a plane). The response
/// does not depend on the step, so it is exact over any step and has no step error.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "models/contact_law.hpp"
#include "models/law_params.hpp"

namespace sinter {

/// The Frenkel law for one contact; reads gamma_s, viscosity, eta_particle and eta_plane.
class FrenkelLaw {
 public:
  using Params = SinteringParams;
  using Input = ContactInput;
  explicit FrenkelLaw(const SinteringParams& p) : p_(p) {
    SINTER_VERIFY(p.viscosity > 0, InputError,
                  "sintering law \"frenkel\": viscosity (Pa s) must be > 0, got " << p.viscosity);
    SINTER_VERIFY(p.gamma_s > 0, InputError, "sintering law \"frenkel\": gamma_s must be > 0");
    SINTER_VERIFY(p.eta_particle > 0, InputError,
                  "eta (particle-particle) must be > 0: with eta = 0 the contact network is a mechanism");
    SINTER_VERIFY(p.eta_plane >= 0, InputError, "eta_plane must be >= 0");
  }
  /// Normal viscosity c_n = 3π η_v R* (N s/m).
  double normal_viscosity(double r_star) const { return 3.0 * M_PI * p_.viscosity * r_star; }
  /// Contact law: C = c_n n nᵀ + η c_n (I − n nᵀ), pull f_s n; the same for any step.
  ContactResponse respond(const ContactInput& in) const {
    const double c_n = normal_viscosity(in.r_star);
    const double c_t = (in.plane ? p_.eta_plane : p_.eta_particle) * c_n;
    const double f_s = 2.25 * M_PI * in.r_star * p_.gamma_s;
    const Eigen::Matrix3d nn = in.n * in.n.transpose();
    ContactResponse r;
    r.C = c_n * nn + c_t * (Eigen::Matrix3d::Identity() - nn);
    r.f = f_s * in.n;
    r.scale = f_s;
    r.bound = std::max(c_n, c_t);
    return r;
  }
  /// Contact law: Coble growth (E4).
  double grow(const ContactInput& in, double dh) const { return coble_bond_radius2(in.a2, in.r_star, dh); }
  /// Contact law: none (the response does not depend on the step).
  double step_error(const ContactInput&, double, double) const { return 0.0; }
  /// Contact law: a²/(4R*), as for any Coble bond.
  double indentation_scale(const ContactInput& in, double floor) const {
    return std::max(in.a2 / (4.0 * in.r_star), floor * in.r_star);
  }
  const SinteringParams& params() const { return p_; }

 private:
  SinteringParams p_;
};
static_assert(is_contact_law<FrenkelLaw>::value, "FrenkelLaw is a contact law");

}  // namespace sinter
