// The three linear-solver backends give the same velocities on a ~1,000-particle sintering step.
#include <gtest/gtest.h>

#include "solvers/cholmod_solver.hpp"
#include "test_support.hpp"

using namespace sinter;

TEST(Backends, CholmodPetscGamgAndEigenCgAgree) {
  test::SinteringStart st(1000, 4e-6, 5);  // a real sintering state, not the green one
  const Sample& s = st.s;
  const ContactNetwork& net = st.net;
  const SinteringLaw& law = st.law;
  std::vector<Eigen::VectorXd> V;
  for (const std::string b : {"cholmod", "petsc", "eigen-cg"}) {
    SolverOptions so;
    so.backend = b;
    so.rtol = 1e-11;
    so.max_iterations = 20000;
    so.petsc_options = "-ksp_type cg -pc_type gamg";
    QuasiStaticSinterer qb(law, StepControl{}, make_linear_solver(so));
    Eigen::VectorXd v;
    const StepRecord r = qb.solve_velocities(s, net, v);
    EXPECT_LT(r.residual, 1e-6) << b;
    V.push_back(v);
    std::printf("%-9s iterations %d\n", b.c_str(), r.iterations);
  }
  const double scale = V[0].norm();
  EXPECT_GT(scale, 0.0);
  EXPECT_LT((V[1] - V[0]).norm() / scale, 1e-6);
  EXPECT_LT((V[2] - V[0]).norm() / scale, 1e-6);
}

TEST(Backends, CholmodReusesTheSymbolicAnalysis) {
  Sample s = test::packed(300, 2.5e-6);
  SinteringLaw law{SinteringParams{}};
  SolverOptions so;
  so.lag_max_iterations = 0;  // fresh factorization of every matrix
  auto solver = std::make_unique<CholmodSolver>(so);
  CholmodSolver* raw = solver.get();
  QuasiStaticSinterer q(law, StepControl{}, std::move(solver));
  ContactNetwork net;
  test::to_sintering(s, net, q);
  Eigen::VectorXd v;
  q.solve_velocities(s, net, v);
  q.solve_velocities(s, net, v);  // same pattern: factorize again, no new analysis
  EXPECT_EQ(raw->factorizations(), 2);
  EXPECT_EQ(raw->analyses(), 1);
}
