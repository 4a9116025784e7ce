#pragma once
/// Bouvard–McMeeking viscous sintering contact law with Coble bond growth (SPEC E1–E4).
#include <Eigen/Core>
#include <cmath>

namespace sinter {

/// Material parameters of the sintering law (SI units) and the temperature.
struct SinteringParams {
  double dbD0b = 1.3e-8;          ///< δb·D0b, boundary diffusion pre-factor × thickness, m^3/s
  double omega = 8.47e-30;        ///< atomic volume Ω, m^3
  double Qb = 475e3;              ///< activation energy, J/mol
  double gamma_s = 1.1;           ///< surface energy γs, J/m^2
  double temperature = 1623.0;    ///< K
  double eta_particle = 1e-3;     ///< tangential viscosity factor η between particles (E3)
  double eta_plane = 0.0;         ///< η between a particle and a plane (E3)

  /// E1: Δb = Ω δb Db / (k T), m^5/(J s).
  double delta_b() const;
  /// E5: normalized time unit τ = R^4/(Δb γs) for mean radius R (m), s.
  double tau(double mean_radius) const;
};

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
};

/// Evaluates the law for one contact; parameters checked once at construction.
class SinteringLaw {
 public:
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
  const SinteringParams& params() const { return p_; }
  double delta_b() const { return delta_b_; }

 private:
  SinteringParams p_;
  double delta_b_;
};

/// E4 integrated: bond radius squared after the indentation changes by dh (m), never decreasing.
inline double coble_bond_radius2(double a2, double r_star, double dh) {
  return dh > 0.0 ? a2 + 4.0 * r_star * dh : a2;
}

}  // namespace sinter

namespace sinter {

/// How a newly formed contact gets its bond radius from its geometry.
enum class InitialBond {
  Coble,     ///< a² = 4 R* h: the radius E4 gives when integrated from first touch (h = 0); default
  Geometric  ///< a² = 2 R* h: the intersection (lens) radius to first order in h
};

/// Initial bond radius squared (m²) of a contact with indentation h (m) and effective radius R* (m).
inline double initial_bond_radius2(InitialBond rule, double r_star, double h) {
  const double hp = h > 0 ? h : 0.0;
  return (rule == InitialBond::Coble ? 4.0 : 2.0) * r_star * hp;
}

}  // namespace sinter

#include <vector>

namespace sinter {

/// The sintering law of every material pair: a reference set for all pairs, optionally replaced for
/// given pairs. A particle–plane bond uses the particle's material with itself. Normalized time (E5)
/// always uses the reference set.
class SinteringLaws {
 public:
  /// One law for every pair (also the implicit conversion used by single-material callers).
  SinteringLaws(const SinteringLaw& reference) : reference_(reference) {}  // NOLINT(google-explicit-constructor)
  /// Replaces the law of the material pair (a, b) (either order) by one with parameters p.
  void set_pair(int a, int b, const SinteringParams& p);
  /// The law of a pair of materials.
  const SinteringLaw& pair(int a, int b) const {
    if (table_.empty()) return reference_;
    const std::size_t n = std::size_t(n_);
    if (a < 0 || b < 0 || a >= n_ || b >= n_) return reference_;
    const int k = table_[std::size_t(a) * n + std::size_t(b)];
    return k < 0 ? reference_ : overrides_[std::size_t(k)];
  }
  const SinteringLaw& reference() const { return reference_; }
  bool uniform() const { return overrides_.empty(); }
  /// True if any law (reference or override) has a non-zero particle–plane η.
  bool any_plane_shear() const;

 private:
  SinteringLaw reference_;
  std::vector<SinteringLaw> overrides_;
  std::vector<int> table_;  // n_ × n_ indices into overrides_, −1 = reference
  int n_ = 0;
};

}  // namespace sinter
