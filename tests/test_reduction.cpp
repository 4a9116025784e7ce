// The reduction stage (docs/physics.md §6) against independent references: homogeneous shrinkage of a NiO
// lattice (exact similarity), a rigid YSZ lattice whose NiO fillers detach (no shrinkage, E8
// porosity), Newton's quadratic convergence, cut-backs, and contacts that form.
#include <gtest/gtest.h>

#include <cmath>

#include "analysis/microstructure.hpp"
#include "analysis/porosity.hpp"
#include "core/error.hpp"
#include "solvers/reduction.hpp"
#include "reduction_support.hpp"

using namespace sinter;

namespace {
const double kPi = std::acos(-1.0);
const double R = test::kClusterRadius;

MaterialTable materials(double nio_strength) { return test::nio_ysz_elastic(nio_strength); }
using test::bond_overlaps;

ReductionSettings settings(int increments) {
  ReductionSettings set;
  set.material = 0;
  set.increments = increments;
  return set;
}

std::unique_ptr<LinearSolver> cholmod() { return make_linear_solver(SolverOptions{}); }

Sample jittered_cluster(int n, unsigned seed) { return test::jittered_cluster(n, seed); }
}  // namespace

// A simple cubic lattice of NiO only, with unbreakable bonds, shrinks by exactly the radius factor
// (1 − ΔV)^{1/3}: the bond rule (neck plane at a fixed fraction of each radius, bond radius ∝ the
// radius) makes the similar lattice force-free, and Newton must find it.
TEST(Reduction, NioLatticeShrinksHomogeneously) {
  Sample s;
  const int n = 4;
  const double spacing = 1.9 * R;
  long id = 0;
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b)
      for (int c = 0; c < n; ++c) s.p.add(id++, spacing * Vec3(a, b, c), R, 0, 0, 0);
  const ContactNetwork net = bond_overlaps(s);
  ASSERT_EQ(net.size(), std::size_t(3 * n * n * (n - 1)));
  Reducer red(s, net, materials(std::numeric_limits<double>::infinity()), settings(5), cholmod());
  IncrementRecord rec;
  for (int k = 1; k <= 5; ++k) rec = red.advance_to(0.41 * k / 5);
  const double f = std::cbrt(1 - 0.41);
  EXPECT_NEAR(rec.radius_factor, f, 1e-15);
  EXPECT_LE(rec.residual, 1e-8);
  EXPECT_EQ(rec.bonds_broken, 0);
  const Sample& out = red.sample();
  // The anchor (lowest id, index 0) is pinned; every other centre moved towards it by the factor f.
  double worst = 0.0;
  for (std::size_t k = 0; k < s.p.size(); ++k) {
    worst = std::max(worst, (out.p.x[k] - out.p.x[0] - f * (s.p.x[k] - s.p.x[0])).norm());
    EXPECT_NEAR(out.p.radius[k], f * R, 1e-15 * R);
  }
  EXPECT_LT(worst, 1e-9 * R);
  // Bond radii follow the particles: a = f a0.
  const ContactNetwork after = red.network();
  ASSERT_EQ(after.size(), net.size());
  for (std::size_t c = 0; c < net.size(); ++c) EXPECT_NEAR(std::sqrt(after.a2[c]), f * std::sqrt(net.a2[c]), 1e-12 * R);
  EXPECT_EQ(red.counts().loose, 0);
}

// A rigid YSZ lattice (220 GPa, unbreakable) with a NiO particle in each inner cell, bonded only to
// the eight YSZ corners by breakable 2 GPa bonds: the NiO bonds break, the NiO particles are left
// loose inside their cells, the lattice springs back (no macroscopic shrinkage) and the porosity is
// E8's no-shrinkage estimate ε_i + ΔV (1 − ε_i) Φ_NiO.
TEST(Reduction, RigidYszLatticeKeepsItsSizeAndReachesE8) {
  Sample s;
  const int n = 5;
  const double L = 1.9 * R;
  // NiO radius such that it overlaps each corner by 0.2 % of R (a small lens).
  const double rn = std::sqrt(3.0) / 2 * L - R + 0.002 * R;
  long id = 0;
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b)
      for (int c = 0; c < n; ++c) s.p.add(id++, L * Vec3(a, b, c), R, 1, 0, 0);
  for (int a = 0; a + 1 < n; ++a)
    for (int b = 0; b + 1 < n; ++b)
      for (int c = 0; c + 1 < n; ++c) s.p.add(id++, L * Vec3(a + 0.5, b + 0.5, c + 0.5), rn, 0, 0, 0);
  const ContactNetwork net = bond_overlaps(s);
  const int n_nio = (n - 1) * (n - 1) * (n - 1);
  ASSERT_EQ(net.size(), std::size_t(3 * n * n * (n - 1) + 8 * n_nio));
  ReductionSettings set = settings(4);
  Reducer red(s, net, materials(10e6), set, cholmod());
  IncrementRecord first = red.advance_to(0.41 / 4);
  EXPECT_EQ(first.bonds_broken, 8 * n_nio);  // all NiO bonds go at the first increment (strain ≈ 1 %)
  for (int k = 2; k <= 4; ++k) red.advance_to(0.41 * k / 4);
  const ReductionCounts cnt = red.counts();
  EXPECT_EQ(cnt.loose, n_nio);
  EXPECT_EQ(cnt.bonds_broken, 8 * n_nio);
  EXPECT_EQ(cnt.detached_clusters, 0);
  // No shrinkage: the YSZ lattice is where it was (to the Newton tolerance, ~1e-8 R).
  double moved = 0.0;
  for (int k = 0; k < n * n * n; ++k) moved = std::max(moved, (red.sample().p.x[std::size_t(k)] - s.p.x[std::size_t(k)]).norm());
  EXPECT_LT(moved, 1e-7 * R);
  // Porosity of the inner cells against E8 with Φ_NiO from the exact volumes.
  Region reg;
  reg.lo = Vec3(0.5 * L, 0.5 * L, 0.5 * L);
  reg.hi = Vec3((n - 1.5) * L, (n - 1.5) * L, (n - 1.5) * L);
  PorosityMeter meter;
  const double voxel = R / 40;
  const double eps_i = meter.porosity(s, reg, voxel);
  const double eps = meter.porosity(red.sample(), reg, voxel);
  // The region runs from the first to the last NiO centre, so along each axis it holds n − 3 whole
  // NiO particles and two halves: (n − 2)³ NiO volumes in ((n − 2) L)³.
  const double v_reg = std::pow((n - 2) * L, 3);
  const double phi = std::pow(n - 2.0, 3) * 4.0 / 3.0 * kPi * rn * rn * rn / ((1 - eps_i) * v_reg);
  const double e8 = e8_porosity(eps_i, 0.41, phi);
  EXPECT_NEAR(eps, e8, 5e-4) << "eps_i " << eps_i << " phi " << phi;
}

// Newton on a geometrically nonlinear, smooth case (jittered mixed cluster, unbreakable bonds, one
// increment of 10 % volume loss): the residual falls quadratically, r_{k+1} ≈ C r_k², so the number
// of correct digits doubles per iteration and few iterations are needed.
TEST(Reduction, NewtonConvergesQuadratically) {
  const Sample s = jittered_cluster(5, 7);
  const ContactNetwork net = bond_overlaps(s);
  ReductionSettings set = settings(1);
  set.newton.tolerance = 1e-13;
  Reducer red(s, net, materials(std::numeric_limits<double>::infinity()), set, cholmod());
  const IncrementRecord rec = red.advance_to(0.10);
  // The rounds continue one Newton sequence (a round that changes nothing re-evaluates its last state).
  std::vector<double> r;
  for (double v : rec.residual_history)
    if (r.empty() || v != r.back()) r.push_back(v);
  ASSERT_GE(r.size(), 3u);
  EXPECT_LE(r.back(), 1e-13);
  EXPECT_LE(rec.newton_iterations, 6);
  EXPECT_EQ(rec.cutbacks, 0);
  std::string hist;
  for (double v : r) hist += " " + std::to_string(std::log10(v));
  // Asymptotic order: log(r_{k+1}/r_0) / log(r_k/r_0) → 2 for the last iterations above round-off.
  bool seen = false;
  for (std::size_t k = 1; k + 1 < r.size(); ++k) {
    if (r[k + 1] < 1e-14 || r[k] > 1e-2 * r[0]) continue;  // not asymptotic yet, or at round-off
    const double order = std::log(r[k + 1] / r[0]) / std::log(r[k] / r[0]);
    EXPECT_GT(order, 1.7) << "log10 residuals:" << hist;
    seen = true;
  }
  EXPECT_TRUE(seen) << "log10 residuals:" << hist;
}

// A single increment to ΔV = 41 % with at most two Newton iterations per solve cannot converge; the
// increment is cut back until it does, and (elastic, no breaking: the equilibrium does not depend on
// the path) it ends where twenty increments end.
TEST(Reduction, CutBacksRecoverWhenNewtonFails) {
  const Sample s = jittered_cluster(4, 11);
  const ContactNetwork net = bond_overlaps(s);
  const MaterialTable mats = materials(std::numeric_limits<double>::infinity());
  ReductionSettings set = settings(1);
  set.newton.max_iterations = 2;
  Reducer coarse(s, net, mats, set, cholmod());
  const IncrementRecord rec = coarse.advance_to(0.41);
  EXPECT_GE(rec.cutbacks, 1);
  EXPECT_NEAR(rec.volume_loss, 0.41, 1e-15);
  Reducer fine(s, net, mats, settings(20), cholmod());
  for (int k = 1; k <= 20; ++k) fine.advance_to(0.41 * k / 20);
  double diff = 0.0;
  for (std::size_t k = 0; k < s.p.size(); ++k)
    diff = std::max(diff, (coarse.sample().p.x[k] - fine.sample().p.x[k]).norm());
  EXPECT_LT(diff, 1e-7 * R);
  // With no cut-backs allowed the same increment fails with a clear error, keeping the last equilibrium.
  set.max_cutbacks = 0;
  Reducer stuck(s, net, mats, set, cholmod());
  EXPECT_THROW(stuck.advance_to(0.41), NumericalError);
  EXPECT_EQ(stuck.volume_loss(), 0.0);
  for (std::size_t k = 0; k < s.p.size(); ++k) EXPECT_EQ(stuck.sample().p.x[k], s.p.x[k]);
}

// Two YSZ particles a small gap apart, each bonded to a NiO particle above them: as the NiO shrinks
// it pulls them together until they touch; a Hertz contact forms and the state is in equilibrium
// with it (the contact force balances the pull of the bonds).
TEST(Reduction, ContactsFormWhenParticlesMeet) {
  Sample s;
  const double gap = 0.01 * R;
  const double half = R + 0.5 * gap;
  s.p.add(0, Vec3(-half, 0, 0), R, 1, 0, 0);
  s.p.add(1, Vec3(half, 0, 0), R, 1, 0, 0);
  s.p.add(2, Vec3(0, 0, 1.6 * R), R, 0, 0, 0);  // NiO, overlapping both YSZ
  const ContactNetwork net = bond_overlaps(s);
  ASSERT_EQ(net.size(), 2u);
  Reducer red(s, net, materials(std::numeric_limits<double>::infinity()), settings(4), cholmod());
  int gained = 0;
  for (int k = 1; k <= 4; ++k) gained += red.advance_to(0.41 * k / 4).contacts_gained;
  EXPECT_EQ(gained, 1);
  const ReductionCounts c = red.counts();
  EXPECT_EQ(c.contacts, 1);
  EXPECT_EQ(c.touching, 1);
  const Sample& out = red.sample();
  const double overlap = 2 * R - (out.p.x[1] - out.p.x[0]).norm();
  EXPECT_GT(overlap, 0.0);
  EXPECT_LT(overlap, 0.01 * R);  // stiff YSZ–YSZ contact against soft NiO bonds
  EXPECT_LT(red.residual_force(), 1e-8 * red.force_scale());
}

// The backends reach the same equilibrium (inexact linear solves, lagged CHOLMOD factor, PETSc CG +
// GAMG with the rigid-body modes, Eigen CG): the Newton tolerance, not the linear solver, sets the
// answer. A jittered mixed cluster with unbreakable bonds shrunk to ΔV 0.41 in four increments.
TEST(Reduction, BackendsReachTheSameEquilibrium) {
  const Sample s = jittered_cluster(5, 3);
  const ContactNetwork net = bond_overlaps(s);
  const MaterialTable mats = materials(std::numeric_limits<double>::infinity());
  std::vector<std::vector<Vec3>> x;
  // Fresh CHOLMOD (exact solves) is the reference; then the lagged factor as the pipeline runs it
  // (zero blocks dropped, adaptive forcing), with fixed forcing, and without dropping; PETSc; Eigen.
  for (const std::string b : {"cholmod", "cholmod-lagged", "cholmod-lagged-fixed", "cholmod-lagged-full", "petsc",
                              "eigen-cg"}) {
    SolverOptions so;
    const bool lagged = b.rfind("cholmod-lagged", 0) == 0;
    so.backend = lagged ? "cholmod" : b;
    so.rtol = 1e-2;  // as the pipeline runs reduction (linear_rtol)
    so.lag_max_iterations = lagged ? 30 : 0;
    so.cholmod_drop_zero_blocks = b == "cholmod-lagged" || b == "cholmod-lagged-fixed";
    so.petsc_options = "-ksp_type cg -pc_type gamg";
    ReductionSettings set = settings(4);
    set.adaptive_rtol = b != "cholmod-lagged-fixed";
    Reducer red(s, net, mats, set, make_linear_solver(so));
    IncrementRecord rec;
    for (int k = 1; k <= 4; ++k) rec = red.advance_to(0.41 * k / 4);
    EXPECT_LE(rec.residual, 1e-8) << b;
    EXPECT_EQ(rec.cutbacks, 0) << b;
    x.push_back(red.sample().p.x);
  }
  for (std::size_t m = 1; m < x.size(); ++m) {
    double diff = 0.0;
    for (std::size_t k = 0; k < s.p.size(); ++k) diff = std::max(diff, (x[m][k] - x[0][k]).norm());
    EXPECT_LT(diff, 1e-7 * R) << "backend " << m;
    Vec3 mean = Vec3::Zero();
    for (std::size_t k = 0; k < s.p.size(); ++k) mean += x[m][k] - x[0][k];
    mean /= double(s.p.size());
    double rest = 0.0;
    for (std::size_t k = 0; k < s.p.size(); ++k) rest = std::max(rest, (x[m][k] - x[0][k] - mean).norm());
    std::printf("backend %zu: max difference %.3g R, mean %.3g R, after the mean %.3g R\n", m, diff / R, mean.norm() / R, rest / R);
  }
}
