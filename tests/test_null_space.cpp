// Null space of K (SPEC §5): unbonded particles, x/y translation, floating clusters. Each case is
// solved and compared with the closed-form velocities of its small configuration.
#include <gtest/gtest.h>

#include "solvers/quasi_static_sintering.hpp"

using namespace sinter;

namespace {
constexpr double R = 0.25e-6;

Sample empty_box() {
  Sample s;
  s.box.periodic_xy = false;
  s.box.top = TopMode::Free;
  s.box.lx = s.box.ly = 40 * R;
  s.box.top_z = 100 * R;
  return s;
}

struct Solved {
  Eigen::VectorXd V;
  NullSpaceInfo ns;
  ContactNetwork net;
};

Solved solve(const Sample& s, const std::string& backend = "cholmod") {
  SinteringLaw law{SinteringParams{}};
  SolverOptions so;
  so.backend = backend;
  QuasiStaticSinterer q(law, StepControl{}, make_linear_solver(so));
  Solved out;
  q.update_contacts(s, out.net);
  q.solve_velocities(s, out.net, out.V);
  out.ns = q.null_space();
  return out;
}

const SinteringLaw& law() {
  static const SinteringLaw l{SinteringParams{}};
  return l;
}
}  // namespace

TEST(NullSpace, UnbondedParticleIsPinnedAndAtRest) {
  Sample s = empty_box();
  const double h = 0.01 * R;
  s.p.add(0, Vec3(10 * R, 10 * R, R - h), R, 0, 0, 0);  // on the bottom plane
  s.p.add(1, Vec3(30 * R, 30 * R, 50 * R), R, 0, 0, 0);  // touches nothing
  Solved r = solve(s);
  EXPECT_EQ(r.ns.isolated_particles, 1);
  EXPECT_EQ(r.V.segment<3>(3).norm(), 0.0);
  // The bonded one sinks into the plane at the force-free rate dh/dt = f_s / c_n (E2 with N = 0).
  const auto t = law().evaluate(4 * R * h, R, true);
  EXPECT_NEAR(-r.V[2] / (t.f_s / t.c_n), 1.0, 1e-8);
}

TEST(NullSpace, LateralTranslationOfAPairOnThePlane) {
  Sample s = empty_box();
  const double h = 0.01 * R, hp = 0.005 * R;
  s.p.add(0, Vec3(10 * R, 10 * R, R - hp), R, 0, 0, 0);
  s.p.add(1, Vec3(12 * R - h, 10 * R, R - hp), R, 0, 0, 0);
  Solved r = solve(s);
  ASSERT_EQ(r.net.size(), 3u);           // one pair bond, two plane bonds
  EXPECT_EQ(r.ns.xy_size.size(), 1u);    // one laterally free cluster ...
  EXPECT_EQ(r.ns.pinned_dofs.size(), 2u + 3u);  // ... anchored in x, y (+ 3 plate dofs)
  // Closed form: x from the pair bond alone, z from each plane bond alone; centroid at rest in x, y.
  const auto pp = law().evaluate(4 * (R / 2) * h, R / 2, false);
  const auto pl = law().evaluate(4 * R * hp, R, true);
  const double vx = 0.5 * pp.f_s / pp.c_n, vz = -pl.f_s / pl.c_n;
  EXPECT_NEAR(r.V[0] / vx, 1.0, 1e-8);
  EXPECT_NEAR(r.V[3] / -vx, 1.0, 1e-8);
  EXPECT_NEAR(r.V[2] / vz, 1.0, 1e-8);
  EXPECT_NEAR(r.V[5] / vz, 1.0, 1e-8);
  EXPECT_NEAR(r.V[1] + r.V[4], 0.0, 1e-12 * std::abs(vx));
}

TEST(NullSpace, FloatingClusterKeepsItsCentroid) {
  Sample s = empty_box();
  const double h = 0.02 * R;
  s.p.add(0, Vec3(10 * R, 10 * R, 0.99 * R), R, 0, 0, 0);  // grounded
  s.p.add(1, Vec3(20 * R, 20 * R, 40 * R), R, 0, 0, 0);    // a free pair in mid-air
  s.p.add(2, Vec3(20 * R, 22 * R - h, 40 * R), R, 0, 0, 0);
  for (const std::string backend : {"cholmod", "eigen-cg", "petsc"}) {
    Solved r = solve(s, backend);
    EXPECT_EQ(r.ns.floating_clusters, 1) << backend;
    const auto pp = law().evaluate(4 * (R / 2) * h, R / 2, false);
    const double vy = 0.5 * pp.f_s / pp.c_n;
    EXPECT_NEAR(r.V[3 * 1 + 1] / vy, 1.0, 1e-6) << backend;
    EXPECT_NEAR(r.V[3 * 2 + 1] / -vy, 1.0, 1e-6) << backend;
    EXPECT_NEAR((r.V.segment<3>(3) + r.V.segment<3>(6)).norm(), 0.0, 1e-9 * vy) << backend;
  }
}

TEST(NullSpace, AnalysisCountsClusters) {
  ContactNetwork net;
  // 0-1 bonded, 1 on the bottom; 2-3 bonded and floating; 4 alone; 5 on the top plate only.
  net.add(ContactKind::Pair, 0, 1, 1e-16, 1e-9);
  net.add(ContactKind::Bottom, 1, -1, 1e-16, 1e-9);
  net.add(ContactKind::Pair, 2, 3, 1e-16, 1e-9);
  net.add(ContactKind::Top, 5, -1, 1e-16, 1e-9);
  NullSpaceInfo ns = analyze_null_space(6, net, true);
  EXPECT_EQ(ns.isolated_particles, 1);
  EXPECT_EQ(ns.floating_clusters, 1);  // {2,3}; {5, plate} is a single particle
  EXPECT_FALSE(ns.plate_free);
  EXPECT_EQ(ns.xy_size.size(), 3u);    // {0,1}, {2,3}, {5} laterally free; particle 4 has no bond
  EXPECT_TRUE(ns.z_grounded[std::size_t(ns.z_cluster[0])]);
  EXPECT_FALSE(ns.z_grounded[std::size_t(ns.z_cluster[2])]);
  EXPECT_FALSE(ns.z_grounded[std::size_t(ns.z_cluster[5])]);
  EXPECT_EQ(ns.z_cluster[6], ns.z_cluster[5]);  // the plate belongs to particle 5's cluster
}
