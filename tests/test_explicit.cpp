// The explicit (mass-scaled) reference integrator and the implicit quasi-static stepper give the
// same sample-height and porosity history on a small case.
#include <gtest/gtest.h>

#include "analysis/porosity.hpp"
#include "solvers/explicit_sintering.hpp"
#include "test_support.hpp"

using namespace sinter;

TEST(Explicit, MatchesImplicitHistory) {
  const Sample start = test::packed(60, 1.6e-6, 21);
  SinteringLaw law{SinteringParams{}};
  const double tau = law.params().tau(start.mean_radius());
  const std::vector<double> times = {2e-6 * tau, 5e-6 * tau, 1e-5 * tau};

  auto history = [&](SinteringStepper& st) {
    Sample s = start;
    ContactNetwork net;
    test::to_sintering(s, net, st);
    std::vector<std::pair<double, double>> out;
    PorosityMeter m;
    for (double t : times) {
      while (s.time < t * (1 - 1e-12)) st.step(s, net, t - s.time);
      out.emplace_back(s.box.top_z, m.porosity(s, measuring_region(s, 0.3e-6, 0.3e-6), 2 * s.mean_radius() / 30));
    }
    return out;
  };
  StepControl ctl;
  QuasiStaticSinterer imp(law, ctl, make_linear_solver(SolverOptions{}));
  const auto a = history(imp);
  const double h0 = start.box.top_z;
  // The explicit answer approaches the quasi-static one as the mass scaling goes down (inertia is
  // what separates them); compare at two scalings, 10x apart.
  double err[2];
  const double scalings[2] = {1e16, 1e15};
  for (int m = 0; m < 2; ++m) {
    ExplicitSinterer exp(law, ctl, test::two_materials(), scalings[m], 0.5, 0.0);
    const auto b = history(exp);
    for (std::size_t k = 0; k < times.size(); ++k)
      std::printf("mass scaling %.0e, t/tau %.0e: height implicit %.6e explicit %.6e, porosity %.5f %.5f\n",
                  scalings[m], times[k] / tau, a[k].first, b[k].first, a[k].second, b[k].second);
    std::printf("explicit substeps: %ld\n", exp.substeps());
    EXPECT_GT(exp.substeps(), 10000);  // the explicit one pays for stability
    err[m] = std::abs(a.back().first - b.back().first) / (h0 - a.back().first);
    if (m == 1) {
      EXPECT_LT(err[m], 0.06);                                   // 6 % of the shrinkage
      EXPECT_LT(std::abs(a.back().second - b.back().second), 1e-3);  // porosity
    }
  }
  EXPECT_GT(err[0] / err[1], 3.0);  // roughly linear in the mass scaling
}
