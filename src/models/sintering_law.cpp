#include "models/sintering_law.hpp"

#include <cmath>

#include "core/error.hpp"

namespace sinter {

namespace {
constexpr double kBoltzmann = 1.380649e-23;  // J/K
constexpr double kGas = 8.314462618;         // J/(mol K)
}  // namespace

double SinteringParams::delta_b() const {
  const double dbDb = dbD0b * std::exp(-Qb / (kGas * temperature));
  return omega * dbDb / (kBoltzmann * temperature);
}

double SinteringParams::tau(double mean_radius) const {
  const double r2 = mean_radius * mean_radius;
  return r2 * r2 / (delta_b() * gamma_s);
}

SinteringLaw::SinteringLaw(const SinteringParams& p) : p_(p), delta_b_(p.delta_b()) {
  SINTER_VERIFY(p.temperature > 0, InputError, "sintering temperature must be > 0 K, got " << p.temperature);
  SINTER_VERIFY(p.dbD0b > 0 && p.omega > 0 && p.gamma_s > 0 && p.Qb >= 0, InputError,
                "sintering parameters dbD0b, omega, gamma_s must be > 0 and Qb >= 0");
  SINTER_VERIFY(p.eta_particle > 0, InputError,
                "eta (particle-particle) must be > 0: with eta = 0 the contact network is a mechanism");
  SINTER_VERIFY(p.eta_plane >= 0, InputError, "eta_plane must be >= 0");
  SINTER_VERIFY(std::isfinite(delta_b_) && delta_b_ > 0, InputError,
                "diffusion parameter Delta_b underflows at T = " << p.temperature << " K");
}

}  // namespace sinter
