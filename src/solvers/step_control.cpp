#include "solvers/step_control.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/domain.hpp"
#include "core/error.hpp"
#include "core/storage.hpp"

namespace sinter {

int form_new_bonds(const Sample& s, ContactNetwork& net, ContactDetector& det, InitialBond rule,
                   const ProcessGroup& group) {
  return add_new_contacts(
      s, net, det, [rule](const ContactGeometry& g, bool) { return initial_bond_radius2(rule, g.r_star, g.h); },
      group);
}

namespace {
/// Velocity of side j of contact c relative to particle i (m/s): j's velocity, the plate's, or 0
/// for the fixed bottom plane.
Vec3 relative_velocity(const ContactNetwork& net, std::size_t c, const Eigen::VectorXd& V, long n) {
  Vec3 vj = Vec3::Zero();
  if (net.kind[c] == ContactKind::Pair) vj = V.segment<3>(3 * long(net.j[c]));
  else if (net.kind[c] == ContactKind::Top) vj = Vec3(0, 0, V[3 * n + 2]);
  return vj - V.segment<3>(3 * long(net.i[c]));
}
}  // namespace

double indentation_rate(const ContactNetwork& net, std::size_t c, const ContactGeometry& g,
                        const Eigen::VectorXd& V, int n) {
  return -g.n.dot(relative_velocity(net, c, V, n));
}

namespace {
/// The speed the displacement limit applies to (m/s): the largest particle speed, or the largest
/// relative velocity across a bond (a plane bond: relative to its plane).
double max_speed(const Sample& s, const ContactNetwork& net, const Eigen::VectorXd& V, DisplacementMeasure m) {
  double vmax = 0.0;
  if (m == DisplacementMeasure::Absolute) {
    for (std::size_t a = 0; a < s.p.size(); ++a) vmax = std::max(vmax, V.segment<3>(3 * long(a)).norm());
    return vmax;
  }
  for (std::size_t c = 0; c < net.size(); ++c)
    vmax = std::max(vmax, relative_velocity(net, c, V, long(s.p.size())).norm());
  return vmax;
}
}  // namespace

double step_error_ratio(const Sample& s, const ContactNetwork& net, const Eigen::VectorXd& V, double dt,
                        const SinteringLaws& laws, const StepControl& ctl, double* displacement_ratio,
                        double* bond_ratio, const ProcessGroup& group) {
  const int n = int(s.p.size());
  double worst = 0.0;
  laws.visit([&](const auto& table) {
    for (std::size_t c = 0; c < net.size(); ++c) {
      const ContactGeometry g = contact_geometry(s, net, c);
      const double rate = indentation_rate(net, c, g, V, n);
      worst = std::max(worst, law_of(table, s, net, c).step_error(law_input(net, c, g, net.a2[c], dt), rate, ctl.max_dh));
    }
  });
  double disp = max_speed(s, net, V, ctl.displacement) * dt / (ctl.max_displacement * s.mean_radius());
  const Domain dom(s, group);  // a share's largest ratios over the group; a whole sample's own
  worst = dom.max(worst);
  disp = dom.max(disp);
  if (displacement_ratio) *displacement_ratio = disp;
  if (bond_ratio) *bond_ratio = worst;
  return std::max(worst, disp);
}

double accuracy_dt(const Sample& s, const ContactNetwork& net, const SinteringLaws& laws, const Eigen::VectorXd& V,
                   const StepControl& ctl, double dt_cap_growth, const ProcessGroup& group) {
  const int n = int(s.p.size());
  double dt = std::numeric_limits<double>::infinity();
  laws.visit([&](const auto& table) {
    for (std::size_t c = 0; c < net.size(); ++c) {
      const ContactGeometry g = contact_geometry(s, net, c);
      const double rate = std::abs(indentation_rate(net, c, g, V, n));
      // Relative change of the contact's state per step: |Δh| ≤ max_dh · the law's indentation scale
      // (a Coble bond, a² = 4R*h: |Δh| ≤ max_dh · h).
      const double scale = law_of(table, s, net, c).indentation_scale(law_input(net, c, g, net.a2[c], 0.0), ctl.h_floor);
      if (rate > 0) dt = std::min(dt, ctl.max_dh * scale / rate);
    }
  });
  double vmax = max_speed(s, net, V, ctl.displacement);
  const Domain dom(s, group);
  dt = dom.min(dt);
  vmax = dom.max(vmax);
  if (vmax > 0) dt = std::min(dt, ctl.max_displacement * s.mean_radius() / vmax);
  if (ctl.dt_max > 0) dt = std::min(dt, ctl.dt_max);
  if (dt_cap_growth > 0) dt = std::min(dt, dt_cap_growth);
  SINTER_VERIFY(std::isfinite(dt) && dt > 0, NumericalError,
                "no finite time step at step " << s.step << ": nothing moves (no bonded contacts?)");
  return dt;
}

void move_geometry(Sample& s, const ContactNetwork& net, const SinteringLaws& laws, const Eigen::VectorXd& V,
                   double dt, std::vector<double>& a2, std::vector<double>& h) {
  const int n = int(s.p.size());
  for (int a = 0; a < n; ++a) s.p.x[a] += dt * V.segment<3>(3 * a);
  s.box.top_z += dt * V[3 * n + 2];
  resize_growing(a2, net.size());
  resize_growing(h, net.size());
  laws.visit([&](const auto& table) {
    for (std::size_t c = 0; c < net.size(); ++c) {
      const ContactGeometry g = contact_geometry(s, net, c);
      a2[c] = law_of(table, s, net, c).grow(law_input(net, c, g, net.a2[c], dt), g.h - net.h[c]);
      h[c] = g.h;
    }
  });
}

}  // namespace sinter
