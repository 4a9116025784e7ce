// The three linear-solver backends give the same velocities on a ~1,000-particle sintering step.
#include <gtest/gtest.h>

#include <algorithm>
#include <unordered_map>

#include "solvers/cholmod_solver.hpp"
#include "solvers/petsc_solver.hpp"
#include "test_support.hpp"

#include <petscsys.h>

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

// Every CHOLMOD ordering solves the same system: the node orderings (METIS or AMD on the particle
// graph, expanded to 3×3 blocks) give the velocities of the scalar orderings, with a factor no
// larger than 1.2 times METIS's on the scalar matrix.
TEST(Backends, CholmodOrderingsAgree) {
  test::SinteringStart st(1000, 4e-6, 5);
  std::vector<Eigen::VectorXd> V;
  std::vector<double> lnz;
  for (const std::string ord : {"metis", "node-metis", "node-amd", "amd", "nesdis"}) {
    SolverOptions so;
    so.cholmod_ordering = ord;
    auto solver = std::make_unique<CholmodSolver>(so);
    CholmodSolver* raw = solver.get();
    QuasiStaticSinterer q(st.law, StepControl{}, std::move(solver));
    Eigen::VectorXd v;
    EXPECT_LT(q.solve_velocities(st.s, st.net, v).residual, 1e-6) << ord;
    V.push_back(v);
    lnz.push_back(raw->timings().factor_nonzeros);
    std::printf("%-10s factor nonzeros %.0f\n", ord.c_str(), lnz.back());
  }
  for (std::size_t k = 1; k < V.size(); ++k) EXPECT_LT((V[k] - V[0]).norm() / V[0].norm(), 1e-8) << k;
  EXPECT_LT(lnz[1], 1.2 * lnz[0]);
}

// Across steps that form new contacts, the node ordering (computed with the near pairs) is reused:
// one ordering for several symbolic analyses, and every solve still meets the equilibrium tolerance
// (the stepper checks it and throws otherwise).
TEST(Backends, CholmodNodeOrderingOutlivesNewContacts) {
  test::SinteringStart st(1000, 4e-6, 0);
  SolverOptions so;
  auto solver = std::make_unique<CholmodSolver>(so);
  CholmodSolver* raw = solver.get();
  QuasiStaticSinterer q(st.law, StepControl{}, std::move(solver));
  int formed = 0;
  for (int k = 0; k < 25; ++k) formed += q.step(st.s, st.net, 0.0).new_contacts;
  std::printf("%d new contacts, %ld analyses, %ld orderings\n", formed, raw->analyses(), raw->timings().orderings);
  EXPECT_GT(formed, 10);
  EXPECT_GT(raw->analyses(), 3);
  EXPECT_LT(raw->timings().orderings, raw->analyses());
}

// Lagged reuse: an older factor preconditions CG on a changed matrix and gives the fresh
// factorization's velocities (to the CG tolerance) without refactoring.
TEST(Backends, CholmodLaggedFactorMatchesFresh) {
  test::SinteringStart st(1000, 4e-6, 3);
  SolverOptions lag;
  lag.lag_max_iterations = 200;
  auto solver = std::make_unique<CholmodSolver>(lag);
  CholmodSolver* raw = solver.get();
  QuasiStaticSinterer q(st.law, StepControl{}, std::move(solver));
  Eigen::VectorXd v;
  q.solve_at(st.s, st.net, st.net.a2, v, 0.0);
  std::vector<double> a2 = st.net.a2;
  for (double& x : a2) x *= 1.005;  // every bond 0.5 % larger: c_n up by 1 %, c_t by 0.5 %
  v.setZero();
  const StepRecord r = q.solve_at(st.s, st.net, a2, v, 0.0);
  EXPECT_EQ(raw->factorizations(), 1);
  EXPECT_GT(r.iterations, 1);
  QuasiStaticSinterer fresh(st.law, StepControl{}, make_linear_solver(SolverOptions{}));
  Eigen::VectorXd w;
  fresh.solve_at(st.s, st.net, a2, w, 0.0);
  EXPECT_LT((v - w).norm() / w.norm(), 1e-7);
}

namespace {
/// An SPD block system on a 12×12 grid of nodes: springs along the grid lines; with `zeros`, the
/// diagonal neighbours are in the pattern too but carry explicit zero blocks (as contacts that may
/// form do in reduction); with `extra` > 0 the first diagonal pair gets a spring of that stiffness.
CsrMatrix grid_system(bool zeros, double extra) {
  const int m = 12, n = m * m;
  std::vector<std::pair<int, int>> springs, blank;
  for (int y = 0; y < m; ++y)
    for (int x = 0; x < m; ++x) {
      const int a = y * m + x;
      if (x + 1 < m) springs.emplace_back(a, a + 1);
      if (y + 1 < m) springs.emplace_back(a, a + m);
      if (x + 1 < m && y + 1 < m) blank.emplace_back(a, a + m + 1);
    }
  std::vector<std::pair<int, int>> edges = springs;
  if (zeros || extra > 0) edges.insert(edges.end(), blank.begin(), blank.end());
  BlockPattern p;
  CsrMatrix K;
  p.build(n, edges, K);
  auto spring = [&](int a, int b, double k) {
    const Eigen::Vector3d d(double(b % m - a % m), double(b / m - a / m), 0.3);
    const Eigen::Matrix3d C = k * (d.normalized() * d.normalized().transpose()) + 0.05 * k * Eigen::Matrix3d::Identity();
    add_block(K, p, a, a, C);
    add_block(K, p, b, b, C);
    add_block(K, p, a, b, -C);
    add_block(K, p, b, a, -C);
  };
  for (const auto& [a, b] : springs) spring(a, b, 1.0 + 0.01 * a);
  if (extra > 0) spring(blank[0].first, blank[0].second, extra);
  for (int a = 0; a < n; ++a) add_block(K, p, a, a, 0.01 * Eigen::Matrix3d::Identity());  // held weakly
  return K;
}
}  // namespace

// Dropping the explicit zero blocks before the factorization changes no solution and leaves the
// factor of the matrix assembled without those pairs (the same node graph, so the same ordering and
// fill); a zero block that becomes nonzero gets a new symbolic analysis and is solved exactly.
TEST(Backends, CholmodDropsZeroBlocks) {
  const CsrMatrix with = grid_system(true, 0.0), without = grid_system(false, 0.0);
  Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(with.n, -1.0, 2.0);
  auto solve = [&](const CsrMatrix& K, bool drop, CholmodSolver& s) {
    s.set_matrix(K);
    Eigen::VectorXd x;
    s.solve(b, x);
    Eigen::VectorXd r;
    K.multiply(x, r);
    EXPECT_LT((r - b).norm() / b.norm(), 1e-12) << drop;
    return x;
  };
  SolverOptions keep, drop;
  drop.cholmod_drop_zero_blocks = true;
  CholmodSolver s_keep(keep), s_drop(drop), s_ref(keep);
  const Eigen::VectorXd x_keep = solve(with, false, s_keep), x_drop = solve(with, true, s_drop);
  solve(without, false, s_ref);
  EXPECT_LT((x_drop - x_keep).norm() / x_keep.norm(), 1e-12);
  EXPECT_EQ(s_drop.timings().factor_nonzeros, s_ref.timings().factor_nonzeros);
  EXPECT_LT(s_drop.timings().factor_nonzeros, s_keep.timings().factor_nonzeros);
  std::printf("factor nonzeros: %.0f with the zero blocks, %.0f without\n", s_keep.timings().factor_nonzeros,
              s_drop.timings().factor_nonzeros);
  // Same pattern, same values: no new analysis. One blank pair becomes a spring: a new analysis.
  solve(with, true, s_drop);
  EXPECT_EQ(s_drop.analyses(), 1);
  const CsrMatrix touched = grid_system(true, 2.0);
  CholmodSolver s_touched_ref(keep);
  const Eigen::VectorXd x1 = solve(touched, true, s_drop), x1_ref = solve(touched, false, s_touched_ref);
  EXPECT_EQ(s_drop.analyses(), 2);
  EXPECT_LT((x1 - x1_ref).norm() / x1_ref.norm(), 1e-12);
}

// Renumbering particles along the Morton curve (as prepare_sintering does) is a permutation that
// brings bonded neighbours closer in memory and changes no physics: the equilibrium velocities of
// every particle, matched by id, equal those of the original numbering.
TEST(Backends, SpatialRenumberingKeepsTheVelocities) {
  Sample a = test::packed(1000, 4e-6, 5);
  Sample b = a;
  const std::vector<std::size_t> order = spatial_order(b);
  std::vector<std::size_t> sorted = order;
  std::sort(sorted.begin(), sorted.end());
  for (std::size_t k = 0; k < sorted.size(); ++k) ASSERT_EQ(sorted[k], k);
  b.p.reorder(order);
  SinteringLaw law{SinteringParams{}};
  QuasiStaticSinterer qa(law, StepControl{}, make_linear_solver(SolverOptions{}));
  QuasiStaticSinterer qb(law, StepControl{}, make_linear_solver(SolverOptions{}));
  ContactNetwork na, nb;
  test::to_sintering(a, na, qa);
  test::to_sintering(b, nb, qb);
  ASSERT_EQ(na.size(), nb.size());
  auto spread = [](const ContactNetwork& n) {
    double d = 0;
    for (std::size_t c = 0; c < n.size(); ++c)
      if (n.kind[c] == ContactKind::Pair) d += std::abs(n.j[c] - n.i[c]);
    return d / double(n.size());
  };
  std::printf("mean index distance of bonded pairs: %.1f before, %.1f after renumbering\n", spread(na), spread(nb));
  EXPECT_LT(spread(nb), 0.5 * spread(na));
  Eigen::VectorXd va, vb;
  qa.solve_velocities(a, na, va);
  qb.solve_velocities(b, nb, vb);
  std::unordered_map<std::int64_t, long> where;  // id -> index in the original numbering
  for (std::size_t k = 0; k < a.p.size(); ++k) where[a.p.id[k]] = long(k);
  double err = 0.0;
  for (std::size_t k = 0; k < b.p.size(); ++k) {
    const long ka = where.at(b.p.id[k]);
    EXPECT_EQ(b.p.x[k], a.p.x[std::size_t(ka)]);
    err = std::max(err, (vb.segment<3>(3 * long(k)) - va.segment<3>(3 * ka)).norm());
  }
  EXPECT_LT(err, 1e-8 * va.lpNorm<Eigen::Infinity>());
}

// A backend that keeps the matrix (PETSc works on the CsrMatrix arrays in place) must follow new
// values set in the same arrays, and a second matrix with the same pattern version: here a 1-D
// chain (tridiagonal, SPD) whose exact solution for b = K·1 is 1, scaled or swapped between solves.
namespace {
// A 1-D chain: tridiagonal, diagonal d·k, off-diagonals −k (SPD for d > 2), pattern version 1.
CsrMatrix chain(int n, double k, double d = 3.0) {
  CsrMatrix K;
  K.n = n;
  K.rowptr.push_back(0);
  for (int r = 0; r < n; ++r) {
    for (int c = std::max(0, r - 1); c <= std::min(n - 1, r + 1); ++c) {
      K.col.push_back(c);
      K.val.push_back(c == r ? d * k : -k);
    }
    K.rowptr.push_back(int(K.col.size()));
  }
  K.pattern_version = 1;
  return K;
}

// A backend as the chain tests use it: tight tolerance, CG + GAMG for PETSc.
std::unique_ptr<LinearSolver> chain_solver(const std::string& backend) {
  SolverOptions so;
  so.backend = backend;
  so.rtol = 1e-12;
  so.petsc_options = "-ksp_type cg -pc_type gamg";
  return make_linear_solver(so);
}
}  // namespace

TEST(Backends, EveryBackendFollowsNewValuesAndNewMatrices) {
  for (const std::string b : {"cholmod", "petsc", "eigen-cg"}) {
    auto solver = chain_solver(b);
    const int n = 300;
    CsrMatrix K = chain(n, 1.0);
    Eigen::VectorXd ones = Eigen::VectorXd::Ones(n), b1(n), x;
    K.multiply(ones, b1);
    solver->set_matrix(K);
    solver->solve(b1, x);
    EXPECT_LT((x - ones).norm() / std::sqrt(n), 1e-9) << b;
    for (double& v : K.val) v *= 2.0;  // same arrays, twice the values: x = 1/2
    solver->set_matrix(K);
    x.setZero(n);
    solver->solve(b1, x);
    EXPECT_LT((x - 0.5 * ones).norm() / std::sqrt(n), 1e-9) << b << " after new values";
    CsrMatrix K4 = chain(n, 4.0);  // another matrix, same pattern version: x = 1/4
    solver->set_matrix(K4);
    x.setZero(n);
    solver->solve(b1, x);
    EXPECT_LT((x - 0.25 * ones).norm() / std::sqrt(n), 1e-9) << b << " on another matrix";
  }
}

// PETSc's lagged preconditioner: kept while the matrices change little (here: scaled by a few per
// cent, which leaves GAMG's iterations unchanged), rebuilt when an old one stops paying (a much
// stiffer chain, nearly singular), and the solutions are those of fresh setups to the tolerance.
TEST(Backends, PetscLaggedPreconditionerIsReusedAndRebuilt) {
  SolverOptions so;
  so.backend = "petsc";
  so.rtol = 1e-10;
  so.petsc_options = "-ksp_type cg -pc_type gamg";
  PetscSolver lagged(so);
  so.petsc_lagged = false;
  PetscSolver fresh(so);
  const int n = 3000;
  CsrMatrix K = chain(n, 1.0);
  Eigen::VectorXd ones = Eigen::VectorXd::Ones(n), b(n), x_lag, x_fresh;
  K.multiply(ones, b);
  for (int k = 0; k < 6; ++k) {
    for (double& v : K.val) v *= 1.02;
    lagged.set_matrix(K);
    fresh.set_matrix(K);
    lagged.solve(b, x_lag);
    fresh.solve(b, x_fresh);
    EXPECT_LT((x_lag - x_fresh).norm() / x_fresh.norm(), 1e-8) << "solve " << k;
  }
  EXPECT_EQ(fresh.setups(), 6);
  EXPECT_EQ(lagged.setups(), 1);  // one setup served all six
  EXPECT_EQ(lagged.reused_solves(), 5);
  // Nearly singular chain (diagonal 2.00001 k): the old preconditioner needs far more iterations
  // than a setup costs, so the solve rebuilds it and still converges to the same answer.
  const long before = lagged.setups();
  CsrMatrix S = chain(n, 1.0, 2.00001);
  Eigen::VectorXd bs(n);
  S.multiply(ones, bs);
  lagged.set_matrix(S);
  fresh.set_matrix(S);
  const SolveReport r = lagged.solve(bs, x_lag);
  fresh.solve(bs, x_fresh);
  EXPECT_EQ(lagged.setups(), before + 1);
  EXPECT_TRUE(r.factorized);
  EXPECT_LT((x_lag - ones).norm() / std::sqrt(double(n)), 1e-4);
  EXPECT_LT((x_lag - x_fresh).norm() / x_fresh.norm(), 1e-6);
  // After invalidate() (stops, checkpoints) the next solve builds a fresh one.
  lagged.invalidate();
  lagged.set_matrix(S);
  lagged.solve(bs, x_lag);
  EXPECT_EQ(lagged.setups(), before + 2);
}

// release() (before a new sparsity pattern replaces K, and at stops): every backend lets go of what
// it built for the old matrix, whose arrays are then freed; a matrix of another size follows, and the
// solve is that of the new matrix. (PETSc 3.18's PCReset left
// GAMG's level solvers at the old sizes: the next setup failed, which this caught.)
TEST(Backends, ReleaseLetsGoOfTheOldMatrix) {
  for (const std::string b : {"cholmod", "petsc", "eigen-cg"}) {
    auto solver = chain_solver(b);
    {
      CsrMatrix K = chain(300, 1.0);
      Eigen::VectorXd ones = Eigen::VectorXd::Ones(300), b1(300), x;
      K.multiply(ones, b1);
      solver->set_matrix(K);
      solver->solve(b1, x);
      EXPECT_LT((x - ones).norm() / std::sqrt(300.0), 1e-9) << b;
      solver->release();
    }  // K's arrays are gone (AddressSanitizer would report a later use)
    CsrMatrix K2 = chain(210, 2.0);  // another pattern and size: x = 1/2
    K2.pattern_version = 2;
    Eigen::VectorXd ones = Eigen::VectorXd::Ones(210), b2(210), x;
    chain(210, 1.0).multiply(ones, b2);
    solver->set_matrix(K2);
    solver->solve(b2, x);
    EXPECT_LT((x - 0.5 * ones).norm() / std::sqrt(210.0), 1e-9) << b << " after release";
    if (auto* p = dynamic_cast<PetscSolver*>(solver.get())) EXPECT_EQ(p->setups(), 2);
  }
}

// PETSc's CG stops on the true residual, as `rtol` promises, not on PETSc's default preconditioned
// norm. The system: a chain of springs, soft (k = 1) in one half and stiff (k = 1e6) in the other,
// each node also tied to the ground by 1e-3 k, loaded in the soft half only. Jacobi-preconditioned,
// the preconditioned norm weighs the stiff half's residual by 1e-6, so with that norm CG stops while
// the true residual is still far above rtol (checked below, so that the system keeps telling the two
// apart); the default must reach rtol in the true norm.
namespace {
CsrMatrix graded_chain(int n) {
  auto spring = [n](int i) { return i < n / 2 ? 1.0 : 1e6; };  // spring between i and i + 1
  CsrMatrix K;
  K.n = n;
  K.rowptr.push_back(0);
  for (int r = 0; r < n; ++r) {
    const double left = r > 0 ? spring(r - 1) : 0.0, right = r + 1 < n ? spring(r) : 0.0;
    const double ground = 1e-3 * std::max(left, right);
    if (r > 0) {
      K.col.push_back(r - 1);
      K.val.push_back(-left);
    }
    K.col.push_back(r);
    K.val.push_back(left + right + ground);
    if (r + 1 < n) {
      K.col.push_back(r + 1);
      K.val.push_back(-right);
    }
    K.rowptr.push_back(int(K.col.size()));
  }
  K.pattern_version = 1;
  return K;
}
double true_residual(const CsrMatrix& K, const Eigen::VectorXd& b, const Eigen::VectorXd& x) {
  Eigen::VectorXd Kx;
  K.multiply(x, Kx);
  return (b - Kx).norm() / b.norm();
}
}  // namespace

TEST(Backends, PetscCgStopsOnTheTrueResidual) {
  const int n = 402;  // PETSc gets block size 3
  const CsrMatrix K = graded_chain(n);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(n);
  for (int r = 0; r < n / 2; ++r) b[r] = std::sin(0.1 * r) + 1.0;
  const double rtol = 1e-8;
  auto solve = [&](const std::string& options) {
    SolverOptions so;
    so.backend = "petsc";
    so.rtol = rtol;
    so.petsc_lagged = false;
    so.petsc_options = options;
    PetscSolver s(so);
    s.set_matrix(K);
    Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
    const SolveReport rep = s.solve(b, x);
    return std::make_pair(true_residual(K, b, x), rep.residual);
  };
  // The default first: a solver's options stay in PETSc's database for the ones created after it.
  const auto [r_default, reported] = solve("-ksp_type cg -pc_type jacobi");
  EXPECT_LE(r_default, rtol * (1 + 1e-6));
  EXPECT_LE(reported, rtol);  // CG's recursive residual in the same norm
  const double r_preconditioned = solve("-ksp_type cg -pc_type jacobi -ksp_norm_type preconditioned").first;
  std::printf("true relative residual: %.3g (default), %.3g (preconditioned norm), rtol %.0e\n", r_default,
              r_preconditioned, rtol);
  EXPECT_GT(r_preconditioned, 10 * rtol);
  PetscOptionsClearValue(nullptr, "-ksp_norm_type");  // for the tests that follow in this process
}

// GAMG's defaults reach PETSc's options database when no -pc_type is given: the smoothers'
// point-block Jacobi and Chebyshev's own eigenvalue estimate (method.md, "Linear solvers"); with
// another preconditioner they stay out (PETSc would list them as unused options).
TEST(Backends, PetscGamgDefaults) {
  // The options database is the process's: start from a clean one whatever ran before in this
  // process (before PETSc is initialized there is no database, and nothing to clear).
  PetscBool initialized = PETSC_FALSE;
  PetscInitialized(&initialized);
  if (initialized)
    for (const char* o : {"-mg_levels_pc_type", "-pc_gamg_use_sa_esteig", "-pc_type", "-ksp_type"})
      PetscOptionsClearValue(nullptr, o);
  char value[64] = "";
  PetscBool set = PETSC_FALSE;
  SolverOptions so;
  so.backend = "petsc";
  so.petsc_options = "-pc_type jacobi";
  {
    PetscSolver jacobi(so);
    PetscOptionsHasName(nullptr, nullptr, "-mg_levels_pc_type", &set);
    EXPECT_FALSE(set);
  }
  PetscOptionsClearValue(nullptr, "-pc_type");
  so.petsc_options = "";
  PetscSolver s(so);
  PetscOptionsGetString(nullptr, nullptr, "-mg_levels_pc_type", value, sizeof value, &set);
  EXPECT_TRUE(set);
  EXPECT_STREQ(value, "pbjacobi");
  PetscBool esteig = PETSC_TRUE;
  PetscOptionsGetBool(nullptr, nullptr, "-pc_gamg_use_sa_esteig", &esteig, &set);
  EXPECT_TRUE(set);
  EXPECT_FALSE(esteig);
}

// The matrix-free operator (ContactOperator, solver.matrix_free) is the assembled, pinned K: both
// applied to the same vectors agree to round-off, on a sintering state whose null-space handling
// pins unknowns (plate on top) and on one without a plate (free top surface).
TEST(Backends, MatrixFreeOperatorIsTheAssembledMatrix) {
  for (TopMode top : {TopMode::Plate, TopMode::Free}) {
    Sample s = test::packed(600, 3e-6);
    SinteringLaw law{SinteringParams{}};
    SolverOptions so;
    so.backend = "petsc";
    so.matrix_free = true;
    so.petsc_split_plate = false;  // K keeps the plate's couplings (PetscSplitPlate... below: without)
    so.rtol = 1e-10;
    QuasiStaticSinterer q(law, StepControl{}, make_linear_solver(so));
    ContactNetwork net;
    test::to_sintering(s, net, q, top);
    Eigen::VectorXd v;
    q.solve_velocities(s, net, v);
    const CsrMatrix& K = q.assembler().matrix();
    const ContactOperator& op = q.assembler().contact_operator();
    ASSERT_EQ(op.n_dofs(), K.n);
    ASSERT_EQ(op.size(), net.size());
    ASSERT_FALSE(q.null_space().pinned_dofs.empty());  // the pinned rows and columns are exercised
    Eigen::VectorXd y_csr, y_op(K.n);
    for (int trial = 0; trial < 3; ++trial) {
      Eigen::VectorXd x = trial == 0 ? v : Eigen::VectorXd(Eigen::VectorXd::Random(K.n));
      K.multiply(x, y_csr);
      op.multiply(x.data(), y_op.data());
      EXPECT_LT((y_op - y_csr).norm(), 1e-13 * y_csr.norm()) << "top " << int(top) << ", trial " << trial;
      for (int d : q.null_space().pinned_dofs) EXPECT_DOUBLE_EQ(y_op[d], y_csr[d]);
    }
  }
}

// PETSc with the matrix-free operator solves the same systems as with the assembled matrix: the
// same velocities to the solver tolerance and the same CG iterations (within one), and the
// operator serves the finest level's smoother as well as CG (several products per iteration).
TEST(Backends, PetscMatrixFreeMatchesAssembled) {
  test::SinteringStart st(1000, 4e-6, 5);
  std::vector<Eigen::VectorXd> V;
  std::vector<int> its;
  for (bool mf : {false, true}) {
    SolverOptions so;
    so.backend = "petsc";
    so.rtol = 1e-11;
    so.max_iterations = 20000;
    so.matrix_free = mf;
    so.petsc_split_plate = false;  // the same preconditioning matrix both ways
    auto solver = std::make_unique<PetscSolver>(so);
    PetscSolver* raw = solver.get();
    EXPECT_EQ(raw->uses_operator(), mf);
    QuasiStaticSinterer q(st.law, StepControl{}, std::move(solver));
    Eigen::VectorXd v;
    const StepRecord r = q.solve_velocities(st.s, st.net, v);
    EXPECT_LT(r.residual, 1e-6);
    V.push_back(v);
    its.push_back(r.iterations);
    if (mf) EXPECT_GT(raw->operator_products(), 3L * r.iterations);
    else EXPECT_EQ(raw->operator_products(), 0);
  }
  std::printf("CG iterations: %d assembled, %d matrix-free\n", its[0], its[1]);
  EXPECT_LE(std::abs(its[1] - its[0]), 1);
  EXPECT_LT((V[1] - V[0]).norm(), 1e-8 * V[0].norm());
}

// The top plate split off the preconditioning matrix (solver.petsc_split_plate): K holds the
// plate's diagonal block alone and no block coupling it to a particle, the operator keeps those
// couplings (K·x and the operator agree on every row for an x that does not move the plate, and
// differ for one that does), and CG with the corrected preconditioner reaches the velocities of
// CHOLMOD, the plate's included, in no more iterations than with the couplings in K.
TEST(Backends, PetscSplitPlateMatchesCoupled) {
  test::SinteringStart st(1000, 4e-6, 5);
  ASSERT_EQ(st.s.box.top, TopMode::Plate);
  const int N = int(st.s.p.size()), zp = 3 * N + 2;
  Eigen::VectorXd v_ref;
  {
    SolverOptions so;
    so.backend = "cholmod";
    QuasiStaticSinterer q(st.law, StepControl{}, make_linear_solver(so));
    q.solve_velocities(st.s, st.net, v_ref);
  }
  ASSERT_GT(std::abs(v_ref[zp]), 0.0);  // the plate moves
  std::vector<int> its;
  for (bool split : {false, true}) {
    SolverOptions so;
    so.backend = "petsc";
    so.rtol = 1e-11;
    so.max_iterations = 20000;
    so.petsc_split_plate = split;
    QuasiStaticSinterer q(st.law, StepControl{}, make_linear_solver(so));
    Eigen::VectorXd v;
    const StepRecord r = q.solve_velocities(st.s, st.net, v);
    EXPECT_LT(r.residual, 1e-6);
    its.push_back(r.iterations);
    EXPECT_LT((v - v_ref).norm(), 1e-8 * v_ref.norm()) << "split " << split;
    EXPECT_NEAR(v[zp], v_ref[zp], 1e-8 * std::abs(v_ref[zp])) << "split " << split;
    const CsrMatrix& K = q.assembler().matrix();
    const ContactOperator& op = q.assembler().contact_operator();
    ASSERT_EQ(q.assembler().decouple_plate(), split);
    int plate_row = 0;  // entries of the plate's z row
    for (int k = K.rowptr[zp]; k < K.rowptr[zp + 1]; ++k) plate_row += K.val[std::size_t(k)] != 0.0 ? 1 : 0;
    if (split) EXPECT_EQ(K.rowptr[zp + 1] - K.rowptr[zp], 3);  // its diagonal block's row, nothing else
    else EXPECT_GT(plate_row, 10);
    Eigen::VectorXd x = Eigen::VectorXd::Random(K.n), y_csr, y_op(K.n);
    x.tail(3).setZero();  // the plate stays: the couplings K lacks contribute nothing
    K.multiply(x, y_csr);
    op.multiply(x.data(), y_op.data());
    EXPECT_LT((y_op.head(3 * N) - y_csr.head(3 * N)).norm(), 1e-13 * y_csr.norm());
    x[zp] = 1.0;  // now it moves: without the couplings in K, the rows of its particles differ
    K.multiply(x, y_csr);
    op.multiply(x.data(), y_op.data());
    if (split) EXPECT_GT((y_op - y_csr).norm(), 1e-3 * y_csr.norm());
    else EXPECT_LT((y_op - y_csr).norm(), 1e-13 * y_csr.norm());
  }
  std::printf("CG iterations: %d with the plate in K, %d split off with the correction\n", its[0], its[1]);
  EXPECT_LE(its[1], its[0] + 1);
}
