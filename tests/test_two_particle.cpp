// E6: two free spheres and a sphere on a fixed plane follow h^3 = h0^3 + (27/8) Δb γs t / R*.
#include <gtest/gtest.h>

#include <cmath>

#include "solvers/quasi_static_sintering.hpp"
#include "pair_samples.hpp"

using namespace sinter;

namespace {

constexpr double R = 0.25e-6;

Sample two_spheres(double h0) { return test::two_spheres(R, h0); }
Sample sphere_on_plane(double h0) { return test::sphere_on_plane(R, h0); }

double analytic_h(double h0, double t, double r_star, const SinteringLaw& law) {
  return std::cbrt(h0 * h0 * h0 + 27.0 / 8.0 * law.delta_b() * law.params().gamma_s * t / r_star);
}

double indentation(const Sample& s) {
  if (s.p.size() == 2) return 2 * R - (s.p.x[1] - s.p.x[0]).norm();
  return R - s.p.x[0].z();
}

// Runs to time t_end with a fixed or adaptive step; returns h(t_end).
double run(Sample s, double t_end, double fixed_dt, Integrator integ, double max_dh = 0.05,
           BondIntegration bonds = BondIntegration::Frozen, int* steps = nullptr) {
  SinteringLaw law{SinteringParams{}};
  StepControl ctl;
  ctl.integrator = integ;
  ctl.bond_integration = bonds;
  ctl.h_floor = 1e-3;
  ctl.fixed_dt = fixed_dt;
  ctl.max_dh = max_dh;
  SolverOptions so;
  QuasiStaticSinterer q(law, ctl, make_linear_solver(so));
  ContactNetwork net;
  q.update_contacts(s, net);
  EXPECT_EQ(net.size(), 1u);
  while (s.time < t_end * (1 - 1e-14)) {
    double cap = t_end - s.time;
    if (fixed_dt > 0) cap = std::min(cap, fixed_dt);
    q.step(s, net, cap);
    if (steps) ++*steps;
  }
  return indentation(s);
}

}  // namespace

TEST(TwoParticle, FreePairFollowsE6) {
  SinteringLaw law{SinteringParams{}};
  const double h0 = 1e-3 * R, rs = R / 2;
  const double t_end = 2e-4 * law.params().tau(R);
  Sample s = two_spheres(h0);
  const double h = run(s, t_end, 0.0, Integrator::Midpoint);
  const double ref = analytic_h(h0, t_end, rs, law);
  EXPECT_GT(ref / h0, 10.0);  // the test spans a real neck growth
  EXPECT_NEAR(h / ref, 1.0, 1e-3);
}

TEST(TwoParticle, SphereOnPlaneFollowsE6) {
  SinteringLaw law{SinteringParams{}};
  const double h0 = 1e-3 * R;
  const double t_end = 2e-4 * law.params().tau(R);
  const double h = run(sphere_on_plane(h0), t_end, 0.0, Integrator::Midpoint);
  const double ref = analytic_h(h0, t_end, R, law);
  EXPECT_NEAR(h / ref, 1.0, 1e-3);
}

// The default local-exact bond integration advances an isolated pair exactly, whatever the step.
TEST(TwoParticle, LocalExactIsExactInOneStep) {
  SinteringLaw law{SinteringParams{}};
  const double h0 = 1e-3 * R;
  const double t_end = 2e-4 * law.params().tau(R);
  for (Integrator integ : {Integrator::Euler, Integrator::Midpoint}) {
    int steps = 0;
    const double h = run(two_spheres(h0), t_end, t_end, integ, 0.05, BondIntegration::LocalExact, &steps);
    EXPECT_EQ(steps, 1);
    EXPECT_NEAR(h / analytic_h(h0, t_end, R / 2, law), 1.0, 1e-10);
    steps = 0;
    const double hp = run(sphere_on_plane(h0), t_end, t_end, integ, 0.05, BondIntegration::LocalExact, &steps);
    EXPECT_NEAR(hp / analytic_h(h0, t_end, R, law), 1.0, 1e-10);
  }
}

// Observed order of time-step convergence of the frozen-bond scheme, fixed dt, against the analytic solution.
TEST(TwoParticle, ObservedOrder) {
  SinteringLaw law{SinteringParams{}};
  const double h0 = 0.05 * R, rs = R / 2;
  const double t_end = 2e-4 * law.params().tau(R);
  const double ref = analytic_h(h0, t_end, rs, law);
  for (Integrator integ : {Integrator::Euler, Integrator::Midpoint}) {
    double err[3];
    for (int k = 0; k < 3; ++k) {
      const double dt = t_end / (80.0 * std::pow(2.0, k));
      err[k] = std::abs(run(two_spheres(h0), t_end, dt, integ, 1e9) - ref) / ref;
    }
    const double p1 = std::log2(err[0] / err[1]), p2 = std::log2(err[1] / err[2]);
    const double expected = integ == Integrator::Euler ? 1.0 : 2.0;
    RecordProperty(integ == Integrator::Euler ? "order_euler" : "order_midpoint", std::to_string(p2));
    std::printf("integrator %s: errors %.3e %.3e %.3e, observed order %.3f %.3f\n",
                integ == Integrator::Euler ? "euler" : "midpoint", err[0], err[1], err[2], p1, p2);
    EXPECT_NEAR(p2, expected, 0.15);
  }
}

// Per material-pair parameters: a pair of materials 0–1 whose pair law has γs ×2 and δbD0b ×3
// follows E6 with those parameters; the reference law still governs the other pairs.
TEST(TwoParticle, MaterialPairParametersFollowE6) {
  SinteringParams ref, hot = ref;
  hot.gamma_s *= 2.0;
  hot.dbD0b *= 3.0;
  const double h0 = 1e-3 * R, t_end = 2000.0;
  for (int other : {1, 0}) {  // partner material 1 (the pair with its own law) or 0 (reference pair)
    Sample s = two_spheres(h0);
    s.p.material[1] = other;
    SinteringLaws laws{SinteringLaw(ref)};
    laws.set_pair(0, 1, hot);
    StepControl ctl;
    QuasiStaticSinterer q(laws, ctl, make_linear_solver(SolverOptions{}));
    ContactNetwork net;
    q.update_contacts(s, net);
    ASSERT_EQ(net.size(), 1u);
    while (s.time < t_end * (1 - 1e-14)) q.step(s, net, t_end - s.time);
    const double expect = analytic_h(h0, t_end, 0.5 * R, SinteringLaw(other == 1 ? hot : ref));
    EXPECT_NEAR(indentation(s) / expect, 1.0, 1e-3) << "partner material " << other;
  }
}
