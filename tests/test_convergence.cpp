// Many-particle time-step convergence: the state at a fixed normalized time for dt, dt/2, dt/4,
// dt/8 converges, and the observed order (from successive differences) is the scheme's.
#include <gtest/gtest.h>

#include <cmath>

#include "analysis/porosity.hpp"
#include "test_support.hpp"

using namespace sinter;

namespace {

struct Result {
  double porosity, top;
};

Result run(const Sample& start, double t_end, double dt, BondIntegration bonds,
           Integrator integ = Integrator::Midpoint, bool midstep_contacts = false) {
  Sample s = start;
  SinteringLaw law{SinteringParams{}};
  StepControl ctl;
  ctl.fixed_dt = dt;
  ctl.bond_integration = bonds;
  ctl.integrator = integ;
  ctl.midstep_contacts = midstep_contacts;
  QuasiStaticSinterer q(law, ctl, make_linear_solver(SolverOptions{}));
  ContactNetwork net;
  test::to_sintering(s, net, q);
  while (s.time < t_end * (1 - 1e-12)) q.step(s, net, t_end - s.time);
  PorosityMeter m;
  const double eps = m.porosity(s, measuring_region(s, 0.5e-6, 0.5e-6), 2 * s.mean_radius() / 40.0);
  return {eps, s.box.top_z};
}

// Runs dt = t_end / (n0 2^k), k = 0..4, with contacts formed at step starts (their error is then
// one-signed, so the differences shrink regularly); returns the observed order of the porosity from
// the three finest runs (successive differences, so no reference solution is assumed).
double observed_order(BondIntegration bonds, const char* name, double t_norm, double n0,
                      Integrator integ = Integrator::Midpoint) {
  const Sample start = test::packed(150, 2.2e-6, 9);
  SinteringLaw law{SinteringParams{}};
  const double t_end = t_norm * law.params().tau(start.mean_radius());
  std::vector<Result> r;
  for (int k = 0; k < 5; ++k) r.push_back(run(start, t_end, t_end / (n0 * std::pow(2.0, k)), bonds, integ));
  double d[4];
  for (int k = 0; k < 4; ++k) d[k] = std::abs(r[k].porosity - r[k + 1].porosity);
  std::printf("%s: porosity", name);
  for (const auto& x : r) std::printf(" %.7f", x.porosity);
  std::printf("; differences %.2e %.2e %.2e %.2e; orders %.2f %.2f %.2f\n", d[0], d[1], d[2], d[3],
              std::log2(d[0] / d[1]), std::log2(d[1] / d[2]), std::log2(d[2] / d[3]));
  for (int k = 0; k < 3; ++k) EXPECT_LT(d[k + 1], d[k]) << name << ": differences must shrink";
  EXPECT_LT(d[3], 1e-5);
  return std::log2(d[1] / d[3]) / 2.0;
}

}  // namespace

// The default scheme (midpoint, local-exact bonds) at a normalized time where the network
// rearranges and new bonds form: porosity differences shrink at least linearly with dt.
TEST(Convergence, LocalExactMidpointConverges) {
  const double p = observed_order(BondIntegration::LocalExact, "local-exact", 2e-6, 4.0);
  EXPECT_GT(p, 1.0);
}

// The lagged midpoint (previous velocities as predictor, one solve per step) converges too.
TEST(Convergence, LaggedMidpointConverges) {
  const double p = observed_order(BondIntegration::LocalExact, "midpoint-lagged", 2e-6, 4.0, Integrator::LaggedMidpoint);
  EXPECT_GT(p, 1.0);
}

// Contacts formed at the mid-step geometry (the default): a contact acts early or late by up to
// dt/2 instead of always late, so the errors of many contacts largely cancel. Against a run with
// 64 times smaller steps, the porosity error at the two coarsest steps is several times smaller
// than with contacts formed at step starts (measured: 4.7×), and it falls as dt → 0 (not
// monotonically: the errors of single contact events have either sign).
TEST(Convergence, MidstepContactsAreMoreAccurate) {
  const Sample start = test::packed(150, 2.2e-6, 9);
  SinteringLaw law{SinteringParams{}};
  const double t_end = 2e-6 * law.params().tau(start.mean_radius());
  const auto at = [&](double n, bool mid) {
    return run(start, t_end, t_end / n, BondIntegration::LocalExact, Integrator::LaggedMidpoint, mid).porosity;
  };
  const double ref = at(4.0 * 64, true), ref_start = at(4.0 * 64, false);
  std::printf("reference %.7f (step-start contacts %.7f)\n", ref, ref_start);
  EXPECT_LT(std::abs(ref - ref_start), 1e-5);  // both converge to the same porosity (voxel noise ~1e-6)
  double e_mid[5], e_start[5];
  for (int k = 0; k < 5; ++k) {
    e_mid[k] = std::abs(at(4.0 * std::pow(2.0, k), true) - ref);
    e_start[k] = std::abs(at(4.0 * std::pow(2.0, k), false) - ref);
    std::printf("dt/%g: error midstep %.2e, step-start %.2e\n", std::pow(2.0, k), e_mid[k], e_start[k]);
  }
  EXPECT_LT(e_mid[0] + e_mid[1], 0.5 * (e_start[0] + e_start[1]));
  EXPECT_LT(e_mid[3] + e_mid[4], 0.5 * (e_mid[0] + e_mid[1]));
}
