// Null space of K (docs/physics.md §5): unbonded particles, x/y translation, floating clusters. Each case is
// solved and compared with the closed-form velocities of its small configuration.
#include <gtest/gtest.h>

#include <algorithm>

#include "solvers/quasi_static_sintering.hpp"
#include "solvers/state_check.hpp"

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

namespace {
/// The pinning by its definition, on every entry of K (the reference for apply_pinning, which visits
/// the pinned rows and the blocks of the pinned columns only): the mean nonzero diagonal of the
/// rows held on the pinned diagonal, zeros elsewhere in the pinned rows and columns, F zeroed there.
double pin_by_scan(const std::vector<int>& pinned, CsrMatrix& K, Eigen::VectorXd& F) {
  auto is_pinned = [&](int d) { return std::find(pinned.begin(), pinned.end(), d) != pinned.end(); };
  double diag = 0.0;
  long count = 0;
  for (int k = 0; k < K.rows(); ++k)
    for (int e = K.rowptr[k]; e < K.rowptr[k + 1]; ++e)
      if (K.col[e] == K.row0 + k && K.val[e] != 0.0) diag += K.val[e], ++count;
  diag /= double(count);
  for (int k = 0; k < K.rows(); ++k) {
    const int r = K.row0 + k;
    for (int e = K.rowptr[k]; e < K.rowptr[k + 1]; ++e)
      if (is_pinned(r) || is_pinned(K.col[e])) K.val[e] = K.col[e] == r ? diag : 0.0;
    if (is_pinned(r)) F[k] = 0.0;
  }
  return diag;
}
}  // namespace

// apply_pinning against the definition, on the rows of a node range (as one rank of a distributed
// run holds them): pinned unknowns of owned nodes, of nodes owned elsewhere that share blocks with
// owned rows, and of nodes with no block here; then swap_entries restores K exactly and pins it again.
TEST(NullSpace, PinningVisitsOnlyThePinnedRowsAndColumnsAndMatchesTheDefinition) {
  const int nodes = 60;
  std::vector<std::pair<int, int>> edges;
  for (int a = 0; a < nodes; ++a)
    for (int b : {a + 1, a + 7, a + 19})
      if (b < nodes) edges.emplace_back(a, b);
  edges.emplace_back(3, 41);  // a long-range block from an owned row to a node owned elsewhere
  for (const NodeRange owned : {NodeRange{0, nodes}, NodeRange{20, 40}}) {
    BlockPattern pattern;
    CsrMatrix K;
    pattern.build(nodes, edges, K, owned);
    for (std::size_t e = 0; e < K.val.size(); ++e) K.val[e] = 1.0 + double((e * 7919) % 101);  // nonzero everywhere
    for (int k = 0; k < K.rows(); ++k)  // one zero diagonal entry: not counted in the mean
      if (K.row0 + k == 3 * 25 + 1)
        for (int e = K.rowptr[k]; e < K.rowptr[k + 1]; ++e)
          if (K.col[e] == K.row0 + k) K.val[e] = 0.0;
    NullSpaceInfo info;
    // owned (25, 30), owned elsewhere and coupled to owned rows (19, 41, 3), uncoupled (55), the
    // last node whole; one dof listed twice.
    info.pinned_dofs = {3 * 3 + 2, 3 * 19, 3 * 19 + 1, 3 * 25 + 2, 3 * 30, 3 * 30, 3 * 41 + 1, 3 * 55,
                        3 * 59, 3 * 59 + 1, 3 * 59 + 2};
    std::sort(info.pinned_dofs.begin(), info.pinned_dofs.end());
    const CsrMatrix unpinned = K;
    CsrMatrix want = K;
    Eigen::VectorXd F = Eigen::VectorXd::LinSpaced(K.rows(), 1.0, 2.0), Fwant = F;
    std::vector<int> unique = info.pinned_dofs;
    unique.erase(std::unique(unique.begin(), unique.end()), unique.end());
    const double dwant = pin_by_scan(unique, want, Fwant);
    SavedEntries saved;
    const double d = apply_pinning(info, K, pattern, F, &saved);
    EXPECT_DOUBLE_EQ(d, dwant) << "owned " << owned.begin << "-" << owned.end;
    EXPECT_EQ(K.val, want.val) << "owned " << owned.begin << "-" << owned.end;
    EXPECT_EQ(F, Fwant);
    long changed = 0;
    for (std::size_t e = 0; e < K.val.size(); ++e) changed += K.val[e] != unpinned.val[e];
    EXPECT_GT(changed, 20);
    EXPECT_LE(long(saved.size()), 2 * changed + 20);  // the replaced entries, not a copy of K
    swap_entries(K, saved);
    EXPECT_EQ(K.val, unpinned.val) << "swap_entries restores the unpinned K";
    swap_entries(K, saved);
    EXPECT_EQ(K.val, want.val);
  }
}

// unsupported_particles reads the diagonal through the pattern: the nodes with a zero or negative
// diagonal entry, and those only.
TEST(NullSpace, UnsupportedParticlesAreThoseWithANonPositiveDiagonal) {
  Sample s = empty_box();
  for (int a = 0; a < 6; ++a) s.p.add(100 + a, Vec3(R * (2 * a + 1), R, R), R, 0, 0, 0);
  std::vector<std::pair<int, int>> edges = {{0, 1}, {1, 2}, {2, 3}, {3, 4}, {4, 5}, {0, 6}};
  BlockPattern pattern;
  CsrMatrix K;
  pattern.build(7, edges, K);
  std::fill(K.val.begin(), K.val.end(), 1.0);
  auto set_diag = [&](int r, double v) {
    for (int e = K.rowptr[r]; e < K.rowptr[r + 1]; ++e)
      if (K.col[e] == r) K.val[e] = v;
  };
  set_diag(3 * 2 + 1, 0.0);
  set_diag(3 * 4 + 2, -1.0);
  const std::vector<std::int64_t> ids = unsupported_particles(s, K, pattern);
  ASSERT_EQ(ids.size(), 2u);
  EXPECT_EQ(ids[0], s.p.id[2]);
  EXPECT_EQ(ids[1], s.p.id[4]);
}
