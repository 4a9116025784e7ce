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

BondResponse ElasticBondLaw::respond(double a, double length, const Eigen::Vector3d& n0,
                                     const Eigen::Vector3d& d) const {
  const double kn = normal_stiffness(a, length), kt = tangential_stiffness(a, length);
  const double l = d.norm();
  const Eigen::Vector3d n = d / l;
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d P0 = I - n0 * n0.transpose();
  const Eigen::Vector3d shear = P0 * d;
  const double stretch = l - length;
  BondResponse r;
  r.force_on_j = -kn * stretch * n - kt * shear;
  r.stiffness = kn * (n * n.transpose()) + (kn * stretch / l) * (I - n * n.transpose()) + kt * P0;
  r.energy = 0.5 * kn * stretch * stretch + 0.5 * kt * shear.squaredNorm();
  const double area = kPi * a * a;
  r.normal_stress = kn * stretch / area;
  r.shear_stress = kt * shear.norm() / area;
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
  r.energy = 0.4 * r.force * overlap;  // (8/15) E* √R* h^{5/2}
  return r;
}

}  // namespace sinter
