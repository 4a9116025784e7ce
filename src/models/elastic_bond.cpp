#include "models/elastic_bond.hpp"

#include <cmath>

namespace sinter {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

double ElasticBondLaw::normal_stiffness(double a, double length) const {
  return p_.youngs_modulus * kPi * a * a / length;
}

double ElasticBondLaw::tangential_stiffness(double a, double length) const {
  return p_.youngs_modulus / (2.0 * (1.0 + p_.poisson)) * kPi * a * a / length;
}

BondResponse ElasticBondLaw::respond(double a, double length, const Eigen::Vector3d& n,
                                     const Eigen::Vector3d& u) const {
  const double kn = normal_stiffness(a, length), kt = tangential_stiffness(a, length);
  const Eigen::Matrix3d nn = n * n.transpose();
  BondResponse r;
  r.stiffness = kn * nn + kt * (Eigen::Matrix3d::Identity() - nn);
  r.force_on_j = -(r.stiffness * u);
  const double area = kPi * a * a;
  const double un = n.dot(u);
  r.normal_stress = kn * un / area;
  r.shear_stress = kt * (u - un * n).norm() / area;
  return r;
}

double hertz_modulus(const ElasticParams& a, const ElasticParams& b) {
  return 1.0 / ((1.0 - a.poisson * a.poisson) / a.youngs_modulus + (1.0 - b.poisson * b.poisson) / b.youngs_modulus);
}

HertzResponse hertz_contact(double e_star, double r_star, double overlap) {
  HertzResponse r;
  if (overlap <= 0.0) return r;
  const double s = std::sqrt(r_star * overlap);
  r.force = 4.0 / 3.0 * e_star * s * overlap;
  r.stiffness = 2.0 * e_star * s;  // d/dh of (4/3) E* √R* h^{3/2}
  return r;
}

}  // namespace sinter
