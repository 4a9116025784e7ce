#pragma once
/// Parameters of the contact laws (data only, SI units): what a case file sets and a law checks once
/// when it is constructed. The laws themselves live beside this header (contact_law.hpp says how).
#include <limits>
#include <string>

namespace sinter {

/// Parameters of the viscous sintering laws (docs/physics.md §4) and the temperature; `law` picks the law
/// from the registry (law_registry.hpp), the other fields are read by the laws that use them.
struct SinteringParams {
  std::string law = "bouvard-mcmeeking";  ///< registry keyword of the contact law
  double dbD0b = 1.3e-8;          ///< δb·D0b, boundary diffusion pre-factor × thickness, m^3/s
  double omega = 8.47e-30;        ///< atomic volume Ω, m^3
  double Qb = 475e3;              ///< activation energy, J/mol
  double gamma_s = 1.1;           ///< surface energy γs, J/m^2
  double temperature = 1623.0;    ///< K
  double eta_particle = 1e-3;     ///< tangential viscosity factor η between particles (E3)
  double eta_plane = 0.0;         ///< η between a particle and a plane (E3)
  double viscosity = 0.0;         ///< Pa s: shear viscosity of a glass phase (law "frenkel" only)

  /// E1: Δb = Ω δb Db / (k T), m^6/(J s) (= m^5/(N s)).
  double delta_b() const;
  /// E5: normalized time unit τ = R^4/(Δb γs) for mean radius R (m), s.
  double tau(double mean_radius) const;
};

/// How a newly formed contact gets its bond radius from its geometry.
enum class InitialBond {
  Coble,     ///< a² = 4 R* h: the radius E4 gives when integrated from first touch (h = 0); default
  Geometric  ///< a² = 2 R* h: the intersection (lens) radius to first order in h
};

/// Elastic constants and strength of a bond or contact material pair (reduction, docs/physics.md §6).
struct ElasticParams {
  double youngs_modulus = 220e9;  ///< E, Pa
  double poisson = 0.3;           ///< ν
  double strength = std::numeric_limits<double>::infinity();  ///< tensile and shear strength, Pa
};

/// Parameters of the compaction contact law (green packing), relative to R*.
struct RepulsionParams {
  double adhesion_overlap = 0.005;  ///< h_eq / R* of a bonded pair
  double break_gap = 0.05;          ///< gap / R* at which a bond is lost
};

}  // namespace sinter
