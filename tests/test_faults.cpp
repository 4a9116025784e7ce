// Numerical faults are detected where they happen and reported with the step, the particle or
// contact ids and the values, leaving the last good state untouched: each fault is triggered on
// purpose (the test-only fault seam, or crafted input) and its report asserted against the
// particle the test chose independently.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/error.hpp"
#include "solvers/cholmod_solver.hpp"
#include "solvers/injected_faults.hpp"
#include "solvers/reduction.hpp"
#include "solvers/state_check.hpp"
#include "reduction_support.hpp"
#include "test_support.hpp"

using namespace sinter;

namespace {
/// The state a failed step must leave behind: the one it started from, bit for bit.
struct Copy {
  std::vector<Vec3> x;
  std::vector<double> a2;
  std::size_t contacts;
  double time, top_z;
  long step;
  explicit Copy(const test::SinteringStart& st)
      : x(st.s.p.x), a2(st.net.a2), contacts(st.net.size()), time(st.s.time), top_z(st.s.box.top_z),
        step(st.s.step) {}
  void expect_same(const test::SinteringStart& st) const {
    EXPECT_EQ(st.s.p.x, x);
    EXPECT_EQ(st.net.size(), contacts);
    EXPECT_EQ(st.net.a2, a2);
    EXPECT_EQ(st.s.time, time);
    EXPECT_EQ(st.s.box.top_z, top_z);
    EXPECT_EQ(st.s.step, step);
  }
};

/// Runs one step of st with fault f and returns the fault it raised (fails the test if none).
NumericalFault step_fault(test::SinteringStart& st, FaultInjection::What what) {
  FaultInjection f;
  f.what = what;
  f.step = st.s.step + 1;
  st.q.set_faults(injected_faults(f));
  try {
    st.q.step(st.s, st.net, 0.0);
  } catch (const NumericalFault& e) {
    return e;
  }
  ADD_FAILURE() << "no fault raised";
  return NumericalFault(FaultKind::LinearSolve, -2, {}, -1, "none");
}

bool contains(const std::string& s, const std::string& what) { return s.find(what) != std::string::npos; }
}  // namespace

TEST(Faults, NanVelocityIsLocated) {
  test::SinteringStart st(400, 2.5e-6, 2);
  const Copy before(st);
  const std::int64_t id = st.s.p.id[st.s.p.size() / 2];
  const NumericalFault f = step_fault(st, FaultInjection::What::NanVelocity);
  EXPECT_EQ(f.kind, FaultKind::NotFinite);
  EXPECT_EQ(f.step, 3);
  ASSERT_EQ(f.particles.size(), 1u);
  EXPECT_EQ(f.particles[0], id);
  EXPECT_TRUE(contains(f.what(), "step 3: the velocity of particle " + std::to_string(id))) << f.what();
  EXPECT_TRUE(contains(f.what(), "nan")) << f.what();
  before.expect_same(st);
}

TEST(Faults, UnheldParticleMakesTheSystemSingular) {
  test::SinteringStart st(400, 2.5e-6, 2);
  const Copy before(st);
  const std::int64_t id = st.s.p.id[st.s.p.size() / 2];
  const NumericalFault f = step_fault(st, FaultInjection::What::Singular);
  EXPECT_EQ(f.kind, FaultKind::Singular);
  EXPECT_EQ(f.step, 3);
  EXPECT_EQ(f.particles, std::vector<std::int64_t>{id});
  EXPECT_TRUE(contains(f.what(), "nothing holds particle " + std::to_string(id))) << f.what();
  before.expect_same(st);
}

TEST(Faults, NegativeBondRadiusIsLocated) {
  test::SinteringStart st(400, 2.5e-6, 2);
  const Copy before(st);
  std::size_t c = 0;  // the stepper corrupts the first pair contact
  while (st.net.kind[c] != ContactKind::Pair) ++c;
  const std::vector<std::int64_t> ids{st.s.p.id[std::size_t(st.net.i[c])], st.s.p.id[std::size_t(st.net.j[c])]};
  const NumericalFault f = step_fault(st, FaultInjection::What::NegativeBond);
  EXPECT_EQ(f.kind, FaultKind::BondRadius);
  EXPECT_EQ(f.step, 3);
  EXPECT_EQ(f.contact, long(c));
  EXPECT_EQ(f.particles, ids);
  EXPECT_TRUE(contains(f.what(), "contact " + std::to_string(c) + " between particle " + std::to_string(ids[0]) +
                                     " and particle " + std::to_string(ids[1])))
      << f.what();
  EXPECT_TRUE(contains(f.what(), "bond radius squared of -")) << f.what();
  before.expect_same(st);
}

TEST(Faults, ParticleLeavingTheDomainIsLocated) {
  test::SinteringStart st(400, 2.5e-6, 2);
  const Copy before(st);
  const std::int64_t id = st.s.p.id[st.s.p.size() / 2];
  const NumericalFault f = step_fault(st, FaultInjection::What::LeaveDomain);
  EXPECT_EQ(f.kind, FaultKind::OutsideDomain);
  EXPECT_EQ(f.step, 3);
  EXPECT_EQ(f.particles, std::vector<std::int64_t>{id});
  EXPECT_TRUE(contains(f.what(), "particle " + std::to_string(id))) << f.what();
  EXPECT_TRUE(contains(f.what(), "left the domain")) << f.what();
  before.expect_same(st);
}

// The domain: a centre below the bottom plane or above the plate has passed through it.
TEST(Faults, DomainBoundsOfAStage) {
  Sample s;
  s.box.lx = 4e-6;
  s.box.ly = 2e-6;
  s.box.top_z = 3e-6;
  s.p.add(7, Vec3(1e-6, 1e-6, 1e-6), 0.25e-6, 0, 0, 0);
  const DomainBounds d = stage_domain(s);
  EXPECT_EQ(d.lo, Vec3(-2e-6, -2e-6, 0.0));
  EXPECT_EQ(d.hi, Vec3(6e-6, 4e-6, 3e-6));
  EXPECT_NO_THROW(check_in_domain(s, nullptr, 0.0, d, 1));
  Eigen::VectorXd V = Eigen::VectorXd::Zero(6);
  V[2] = -1.0;  // 1 m/s down: after 1.1 µs the centre is at z = -0.1 µm
  EXPECT_NO_THROW(check_in_domain(s, &V, 0.9e-6, d, 1));
  EXPECT_THROW(check_in_domain(s, &V, 1.1e-6, d, 1), NumericalFault);
  s.box.top = TopMode::Free;
  s.box.bottom_free = true;
  const DomainBounds free = stage_domain(s);
  EXPECT_EQ(free.lo.z(), -2e-6);
  EXPECT_DOUBLE_EQ(free.hi.z(), 5e-6);
  s.p.add(8, Vec3(3e-6, 1e-6, 2e-6), 0.5e-6, 0, 0, 0);  // centres span 2 µm in x: margin 1 + 0.5 µm
  const DomainBounds around = free_domain(s);
  EXPECT_DOUBLE_EQ(around.lo.x(), -0.5e-6);
  EXPECT_DOUBLE_EQ(around.hi.x(), 4.5e-6);
  EXPECT_DOUBLE_EQ(around.lo.z(), -0.5e-6);
  EXPECT_DOUBLE_EQ(around.hi.z(), 3.5e-6);
}

// CHOLMOD's own detection of a singular system that no diagonal reveals: node 1's x and y
// unknowns are coupled by [[1, 1], [1, 1]]. The fault names one of those two unknowns.
TEST(Faults, CholmodNamesTheSingularUnknown) {
  CsrMatrix K;
  K.n = 6;
  K.rowptr = {0, 1, 2, 3, 5, 7, 8};
  K.col = {0, 1, 2, 3, 4, 3, 4, 5};
  K.val = {2, 2, 2, 1, 1, 1, 1, 2};
  K.pattern_version = 1;
  SolverOptions so;
  so.cholmod_ordering = "amd";
  CholmodSolver solver(so);
  solver.set_matrix(K);
  Eigen::VectorXd b = Eigen::VectorXd::Ones(6), x;
  try {
    solver.solve(b, x);
    FAIL() << "a singular matrix was factorized";
  } catch (const NumericalFault& f) {
    EXPECT_EQ(f.kind, FaultKind::Singular);
    EXPECT_TRUE(f.dof == 3 || f.dof == 4) << f.dof;
  }
}

// A linear solve that fails (crafted input: an iteration limit far too small) is reported with the
// step, the solver and its residual; the state is the one the step started from.
TEST(Faults, LinearSolveFailureIsReported) {
  for (const std::string backend : {"eigen-cg", "petsc"}) {
    test::SinteringStart st(400, 2.5e-6, 2);
    SolverOptions so;
    so.backend = backend;
    so.max_iterations = 3;
    so.petsc_options = "-ksp_type cg -pc_type jacobi -ksp_max_it 3";
    QuasiStaticSinterer q(st.law, StepControl{}, make_linear_solver(so));
    const Copy before(st);
    try {
      q.step(st.s, st.net, 0.0);
      ADD_FAILURE() << backend << ": no fault";
    } catch (const NumericalFault& f) {
      EXPECT_EQ(f.kind, FaultKind::LinearSolve) << backend;
      EXPECT_EQ(f.step, 3) << backend;
      EXPECT_TRUE(contains(f.what(), "step 3: ")) << f.what();
      EXPECT_TRUE(contains(f.what(), backend == "petsc" ? "DIVERGED_ITS" : "in 3 iterations")) << f.what();
    }
    before.expect_same(st);
  }
}

TEST(Faults, InjectionSpecIsParsed) {
  const FaultInjection f = parse_fault_injection("negative-bond@12", "X");
  EXPECT_EQ(f.what, FaultInjection::What::NegativeBond);
  EXPECT_EQ(f.step, 12);
  EXPECT_EQ(parse_fault_injection("", "X").what, FaultInjection::What::None);
  for (const char* bad : {"nan-velocity", "nan@3", "singular@", "singular@x", "singular@-1", "singular@3x"})
    EXPECT_THROW(parse_fault_injection(bad, "X"), InputError) << bad;
}

// The seam's test implementation changes exactly what its kind names, at its step only, and an
// unarmed seam nothing: 3 particles and the plate, a dense 12×12 K.
TEST(Faults, InjectedFaultsCorruptOnlyTheirTarget) {
  EXPECT_FALSE(injected_faults(FaultInjection{}).armed());
  Sample s;
  for (int k = 0; k < 3; ++k) s.p.add(10 + k, Vec3(k * 1e-6, 0.0, 1e-6), 0.5e-6, 0, 0, 0);
  CsrMatrix K0;
  K0.n = 12;
  for (int r = 0; r <= 12; ++r) K0.rowptr.push_back(12 * r);
  for (int r = 0; r < 12; ++r)
    for (int c = 0; c < 12; ++c) {
      K0.col.push_back(c);
      K0.val.push_back(1.0 + r + 12 * c);
    }
  const Eigen::VectorXd F0 = Eigen::VectorXd::LinSpaced(12, 1.0, 12.0);
  FaultInjection f;
  f.what = FaultInjection::What::Singular;
  f.step = 2;
  const FaultSeam singular = injected_faults(f);
  CsrMatrix K = K0;
  Eigen::VectorXd F = F0, V = F0;
  singular.system(1, s, K, &F);  // not its step
  singular.solution(2, s, V);    // not its point
  EXPECT_EQ(K.val, K0.val);
  EXPECT_EQ(F, F0);
  EXPECT_EQ(V, F0);
  singular.system(2, s, K, &F);  // node 3 / 2 = 1: rows and columns 3..5
  for (int r = 0; r < 12; ++r)
    for (int c = 0; c < 12; ++c) {
      const bool held = r / 3 != 1 && c / 3 != 1;
      EXPECT_EQ(K.val[std::size_t(12 * r + c)], held ? 1.0 + r + 12 * c : 0.0) << r << " " << c;
    }
  for (int r = 0; r < 12; ++r) EXPECT_EQ(F[r], r / 3 == 1 ? 0.0 : 1.0 + r) << r;

  f.what = FaultInjection::What::NanVelocity;
  injected_faults(f).solution(2, s, V);  // particle 3 / 2 = 1, its x entry
  for (int r = 0; r < 12; ++r) EXPECT_EQ(std::isnan(V[r]), r == 3) << r;

  f.what = FaultInjection::What::LeaveDomain;
  std::vector<Vec3> x = s.p.x;
  const DomainBounds d{Vec3(-1e-6, -1e-6, 0.0), Vec3(3e-6, 1e-6, 2e-6)};
  injected_faults(f).centres(2, x, d);  // one domain height (2 µm) below its bottom
  EXPECT_EQ(x[1], Vec3(1e-6, 0.0, -2e-6));
  EXPECT_EQ(x[0], s.p.x[0]);
  EXPECT_EQ(x[2], s.p.x[2]);

  f.what = FaultInjection::What::NegativeBond;
  ContactNetwork net;
  net.add(ContactKind::Bottom, 0, -1, 1e-14, 0.0);
  net.add(ContactKind::Pair, 0, 1, 2e-14, 0.0);
  net.add(ContactKind::Pair, 1, 2, 3e-14, 0.0);
  std::vector<double> a2{1e-14, 2e-14, 3e-14};
  injected_faults(f).bond_radii(1, net, a2);
  EXPECT_EQ(a2, (std::vector<double>{1e-14, 2e-14, 3e-14}));
  injected_faults(f).bond_radii(2, net, a2);  // the first pair contact only
  EXPECT_EQ(a2, (std::vector<double>{1e-14, -2e-14, 3e-14}));
}

namespace {
/// A jittered 4×4×4 cluster of NiO (2 GPa) and YSZ particles, every overlap bonded (unbreakable),
/// with ids from 100 (so that ids and indices differ).
struct Cluster {
  Sample s = test::jittered_cluster(4, 5, 100);
  ContactNetwork net = test::bond_overlaps(s);
  MaterialTable mats = test::nio_ysz_elastic(std::numeric_limits<double>::infinity());
  /// Reduces to ΔV 0.2 in two increments with fault `what` in the second; returns the fault.
  NumericalFault fault(FaultInjection::What what, ReductionSettings set = {}) {
    set.material = 0;
    set.increments = 2;
    Reducer red(s, net, mats, set, make_linear_solver(SolverOptions{}));
    FaultInjection f;
    f.what = what;
    f.step = 2;
    red.set_faults(injected_faults(f));
    red.advance_to(0.1);
    const std::vector<Vec3> x = red.sample().p.x;
    try {
      red.advance_to(0.2);
    } catch (const NumericalFault& e) {
      EXPECT_EQ(red.volume_loss(), 0.1);  // the last equilibrium is kept
      EXPECT_EQ(red.sample().p.x, x);
      return e;
    }
    ADD_FAILURE() << "no fault raised";
    return NumericalFault(FaultKind::LinearSolve, -2, {}, -1, "none");
  }
};
}  // namespace

TEST(Faults, ReductionFaultsAreLocated) {
  Cluster c;
  const std::int64_t id = c.s.p.id[c.s.p.size() / 2];
  NumericalFault f = c.fault(FaultInjection::What::NanVelocity);
  EXPECT_EQ(f.kind, FaultKind::NotFinite);
  EXPECT_EQ(f.step, 2);
  EXPECT_EQ(f.particles, std::vector<std::int64_t>{id});
  EXPECT_TRUE(contains(f.what(), "Newton displacement of particle " + std::to_string(id))) << f.what();

  f = c.fault(FaultInjection::What::LeaveDomain);
  EXPECT_EQ(f.kind, FaultKind::OutsideDomain);
  EXPECT_EQ(f.particles, std::vector<std::int64_t>{id});

  // A singular tangent: each cut-back fails the same way, and the report says why.
  ReductionSettings few;
  few.max_cutbacks = 2;
  f = c.fault(FaultInjection::What::Singular, few);
  EXPECT_EQ(f.kind, FaultKind::Equilibrium);
  EXPECT_TRUE(contains(f.what(), "reduction increment 2: no equilibrium")) << f.what();
  EXPECT_TRUE(contains(f.what(), "singular or not positive definite")) << f.what();
  EXPECT_TRUE(contains(f.what(), "particle " + std::to_string(id))) << f.what();

  // Newton that runs out of iterations names the particle with the largest residual.
  ReductionSettings stiff;
  stiff.material = 0;
  stiff.max_cutbacks = 0;
  stiff.newton.max_iterations = 1;
  Reducer red(c.s, c.net, c.mats, stiff, make_linear_solver(SolverOptions{}));
  try {
    red.advance_to(0.41);
    FAIL() << "Newton converged in one iteration";
  } catch (const NumericalFault& e) {
    EXPECT_EQ(e.kind, FaultKind::Equilibrium);
    EXPECT_EQ(e.step, 1);
    EXPECT_TRUE(contains(e.what(), "Newton stopped after 1 iterations")) << e.what();
    ASSERT_EQ(e.particles.size(), 1u);
    EXPECT_TRUE(contains(e.what(), "largest on particle " + std::to_string(e.particles[0]))) << e.what();
  }
  EXPECT_EQ(red.volume_loss(), 0.0);
  EXPECT_EQ(red.sample().p.x, c.s.p.x);
}
