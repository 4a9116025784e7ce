#pragma once
/// Bouvard–McMeeking viscous sintering contact law with Coble bond growth (docs/physics.md E1–E4), registry
/// keyword "bouvard-mcmeeking" (the default); a contact law in the sense of contact_law.hpp.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "models/contact_law.hpp"
#include "models/law_params.hpp"

namespace sinter {

/// The 3×3 viscosity block and sintering force of one bonded contact (E2, E3, E7).
struct SinteringContactTerms {
  double c_n = 0.0;   ///< normal viscosity π a^4/(8 Δb), N s/m
  double c_t = 0.0;   ///< tangential viscosity η π a^2 R*^2/(2 Δb), N s/m
  double f_s = 0.0;   ///< sintering pull (9/4) π R* γs, N (pulls the pair together)
  /// C = c_n n nᵀ + c_t (I − n nᵀ).
  Eigen::Matrix3d block(const Eigen::Vector3d& n) const {
    Eigen::Matrix3d nn = n * n.transpose();
    return c_n * nn + c_t * (Eigen::Matrix3d::Identity() - nn);
  }
  /// The contact law's answer: block C, force f_s n on the first end (towards the second).
  ContactResponse response(const Eigen::Vector3d& n) const {
    ContactResponse r;
    r.C = block(n);
    r.f = f_s * n;
    r.scale = f_s;
    r.bound = std::max(c_n, c_t);
    return r;
  }
};

/// Evaluates the law for one contact; parameters checked once at construction.
class SinteringLaw {
 public:
  using Params = SinteringParams;
  using Input = ContactInput;
  explicit SinteringLaw(const SinteringParams& p);
  /// Terms for bond radius squared a2 (m^2), effective radius R* (m); plane = true for particle–plane.
  SinteringContactTerms evaluate(double a2, double r_star, bool plane) const {
    SinteringContactTerms t;
    t.c_n = M_PI * a2 * a2 / (8.0 * delta_b_);
    const double eta = plane ? p_.eta_plane : p_.eta_particle;
    t.c_t = eta * M_PI * a2 * r_star * r_star / (2.0 * delta_b_);
    t.f_s = 2.25 * M_PI * r_star * p_.gamma_s;
    return t;
  }
  /// Terms averaged over a step of length dt (s) along the force-free path of E2+E4 ("local-exact"
  /// bond integration): the bond grows as (a²)³ = (a₀²)³ + 216 R*² γs Δb t, and c_n is replaced by
  /// c_eff = f_s dt / Δh so that a force-free contact advances exactly; c_t uses the mean a² of the
  /// step. As dt → 0 this tends to evaluate(); an isolated pair (E6) is exact for any dt, and a new
  /// contact (a → 0) gets a finite stiffness instead of the singular c_n ∝ a⁴.
  SinteringContactTerms evaluate_over_step(double a2, double r_star, bool plane, double dt) const {
    if (dt <= 0) return evaluate(a2, r_star, plane);
    SinteringContactTerms t;
    t.f_s = 2.25 * M_PI * r_star * p_.gamma_s;
    const double du = force_free_growth(a2, r_star, dt);
    const double dh = du / (4.0 * r_star);
    t.c_n = t.f_s * dt / dh;
    const double eta = plane ? p_.eta_plane : p_.eta_particle;
    t.c_t = eta * M_PI * (a2 + 0.5 * du) * r_star * r_star / (2.0 * delta_b_);
    return t;
  }
  /// Increment of a² (m²) over dt (s) of a force-free bond (E2 with N = 0, E4).
  double force_free_growth(double a2, double r_star, double dt) const {
    const double k = 216.0 * r_star * r_star * p_.gamma_s * delta_b_ * dt;  // increment of (a²)³, m⁶
    if (a2 > 0) return a2 * std::expm1(std::log1p(k / (a2 * a2 * a2)) / 3.0);
    return std::cbrt(k);
  }
  /// Normal force N (compression positive, E2) for indentation rate dhdt (m/s).
  double normal_force(double a2, double r_star, double dhdt) const {
    return M_PI * a2 * a2 / (8.0 * delta_b_) * dhdt - 2.25 * M_PI * r_star * p_.gamma_s;
  }

  /// Contact law: E2/E3 block and pull, averaged over in.dt (local-exact; in.dt = 0: instantaneous).
  ContactResponse respond(const ContactInput& in) const {
    return evaluate_over_step(in.a2, in.r_star, in.plane, in.dt).response(in.n);
  }
  /// Contact law: Coble growth (E4).
  double grow(const ContactInput& in, double dh) const { return coble_bond_radius2(in.a2, in.r_star, dh); }
  /// Contact law: the normal-force error |c_eff − c_n(a²_mid)|·|dh/dt| of the step-averaged viscosity
  /// against the mid-step viscosity on the actual path (a² advanced by E4 at `rate` for dt/2),
  /// relative to tolerance · f_s.
  double step_error(const ContactInput& in, double rate, double tolerance) const {
    const double du_act = rate > 0 ? 4.0 * in.r_star * rate * in.dt : 0.0;
    const SinteringContactTerms used = evaluate_over_step(in.a2, in.r_star, in.plane, in.dt);
    const SinteringContactTerms mid = evaluate(in.a2 + 0.5 * du_act, in.r_star, in.plane);
    return std::abs(used.c_n - mid.c_n) * std::abs(rate) / (tolerance * used.f_s);
  }
  /// Contact law: a²/(4R*), the indentation of a Coble bond of this radius (= h for a² = 4R*h).
  double indentation_scale(const ContactInput& in, double floor) const {
    return std::max(in.a2 / (4.0 * in.r_star), floor * in.r_star);
  }
  const SinteringParams& params() const { return p_; }
  double delta_b() const { return delta_b_; }

 private:
  SinteringParams p_;
  double delta_b_;
};
static_assert(is_contact_law<SinteringLaw>::value, "SinteringLaw is a contact law");

/// Initial bond radius squared (m²) of a contact with indentation h (m) and effective radius R* (m).
inline double initial_bond_radius2(InitialBond rule, double r_star, double h) {
  const double hp = h > 0 ? h : 0.0;
  return (rule == InitialBond::Coble ? 4.0 : 2.0) * r_star * hp;
}

}  // namespace sinter
