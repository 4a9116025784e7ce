// Distributed runs, run by ctest under mpirun on 2 and on 3 processes: the split of the
// nodes, assembly, solve, sintering steps, per-step porosity and reduction. Every check compares
// the distributed result with an independent serial one computed on each rank: the serial
// assembler (all rows), CHOLMOD (a direct solve), the serial porosity meter and reduction.
#include <gtest/gtest.h>
#include <dlfcn.h>
#include <hdf5.h>
#include <petscsys.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <random>

#include "assembly/contact_assembly.hpp"
#include "core/domain.hpp"
#include "assembly/contact_detection.hpp"
#include "analysis/microstructure.hpp"
#include "analysis/porosity.hpp"
#include "app/pipeline.hpp"
#include "parallel/null_space_share.hpp"
#include "parallel/partition.hpp"
#include "io/snapshot.hpp"
#include "solvers/petsc_solver.hpp"
#include "solvers/quasi_static_sintering.hpp"
#include "solvers/reduction.hpp"
#include "reduction_support.hpp"
#include "test_support.hpp"

using namespace sinter;
using namespace sinter::test;

namespace {

ProcessGroup world() { return ProcessGroup(MPI_COMM_WORLD); }

/// PETSc (CG + GAMG, the defaults) to a relative residual of 1e-12: distributed runs then differ
/// from the serial direct solve by little more than round-off.
SolverOptions tight_petsc() {
  SolverOptions so;
  so.backend = "petsc";
  so.rtol = 1e-12;
  return so;
}

/// K and F of the sintering system of (s, net), assembled on the group's rows, pinned.
struct System {
  ContactAssembler a;
  Eigen::VectorXd F;
  explicit System(const ProcessGroup& g) { a.set_group(g); }
  void assemble(const Sample& s, const ContactNetwork& net, const SinteringLaw& law) {
    a.prepare(s, net);
    a.assemble(
        net,
        [&](std::size_t c) {
          const ContactGeometry geo = contact_geometry(s, net, c);
          const SinteringContactTerms t =
              law.evaluate_over_step(net.a2[c], geo.r_star, net.kind[c] != ContactKind::Pair, 0.0);
          return ContactBlock{t.block(geo.n), t.f_s * geo.n};
        },
        F);
    const NullSpaceInfo ns = analyze_null_space(int(s.p.size()), net, true, false);
    const double diag = apply_pinning(ns, a.matrix(), a.pattern(), F, nullptr, a.group());
    a.contact_operator().set_pinning(ns.pinned_dofs, diag);  // recorded only if asked for
  }
};

/// Largest |x_rank − x_0| over the ranks: the vectors every rank should hold alike.
double spread_over_ranks(const ProcessGroup& g, Eigen::VectorXd x) {
  Eigen::VectorXd x0 = x;
  MPI_Bcast(x0.data(), int(x0.size()), MPI_DOUBLE, 0, g.comm());
  return g.max((x - x0).cwiseAbs().maxCoeff());
}

/// A packed, bonded sample after a few sintering steps (the same on every rank: packing is deterministic).
struct Start {
  Sample s;
  ContactNetwork net;
  SinteringLaw law{SinteringParams{}};
  explicit Start(long n, double lateral) : s(packed(n, lateral)) {
    QuasiStaticSinterer q{law, StepControl{}, make_linear_solver(SolverOptions{})};
    to_sintering(s, net, q);
    s.p.reorder(spatial_order(s));
    net.clear();
    q.update_contacts(s, net);
    for (int k = 0; k < 3; ++k) q.step(s, net, 0.0);
  }
};

}  // namespace

TEST(Distributed, NodeRangesCoverEveryNodeOnce) {
  const ProcessGroup g = world();
  for (int n : {1, 2, 3, 7, 1001}) {
    int next = 0;
    for (int r = 0; r < g.size(); ++r) {
      const NodeRange o = g.owned_nodes(n, r);
      EXPECT_EQ(o.begin, next) << n << " nodes, rank " << r;
      EXPECT_GE(o.size(), 0);
      EXPECT_LE(o.size(), (n - 1) / g.size() + 2);  // near-equal shares (+1 for the plate)
      next = o.end;
    }
    EXPECT_EQ(next, n);
    EXPECT_TRUE(g.owned_nodes(n, g.size() - 1).contains(n - 1)) << "the plate goes with the last rank";
  }
}

// Each rank's rows of the distributed K and its entries of F are those of the serial assembly, bit
// for bit (the same contacts are added in the same order), whatever the split; only the diagonal
// entries of pinned unknowns (the mean diagonal, summed in another order) may differ at round-off.
TEST(Distributed, OwnedRowsEqualTheSerialAssembly) {
  const ProcessGroup g = world();
  ASSERT_GT(g.size(), 1) << "run under mpirun -n 2 or more";
  Start st(400, 3.0e-6);
  System serial{ProcessGroup()}, dist{g};
  serial.assemble(st.s, st.net, st.law);
  dist.assemble(st.s, st.net, st.law);
  const CsrMatrix &K = serial.a.matrix(), &Kd = dist.a.matrix();
  const NodeRange own = g.owned_nodes(int(st.s.p.size()) + 1);
  ASSERT_EQ(Kd.row0, 3 * own.begin);
  ASSERT_EQ(Kd.rows(), 3 * own.size());
  ASSERT_EQ(Kd.n, K.n);
  long mismatches = 0;
  for (int k = 0; k < Kd.rows(); ++k) {
    const int r = Kd.row0 + k;
    ASSERT_EQ(Kd.rowptr[k + 1] - Kd.rowptr[k], K.rowptr[r + 1] - K.rowptr[r]) << "row " << r;
    for (int e = 0; e < Kd.rowptr[k + 1] - Kd.rowptr[k]; ++e) {
      mismatches += Kd.col[Kd.rowptr[k] + e] != K.col[K.rowptr[r] + e];
      const double vd = Kd.val[Kd.rowptr[k] + e], v = K.val[K.rowptr[r] + e];
      const bool pinned_diagonal = K.col[K.rowptr[r] + e] == r && serial.F[r] == 0.0;
      mismatches += pinned_diagonal ? std::abs(vd - v) > 1e-13 * std::abs(v) : vd != v;
    }
    mismatches += dist.F[r] != serial.F[r];
  }
  EXPECT_EQ(mismatches, 0);
  // Contacts across ranks exist (else the split would test nothing).
  long across = 0;
  for (std::size_t c = 0; c < st.net.size(); ++c)
    if (st.net.j[c] >= 0 && own.contains(st.net.i[c]) != own.contains(st.net.j[c])) ++across;
  EXPECT_GT(g.sum(across), 0);
}

// The distributed PETSc solve (MPIAIJ, CG + GAMG) agrees with CHOLMOD on the whole system, and
// every rank ends with the same whole solution.
TEST(Distributed, SolveAgreesWithCholmodOnEveryRank) {
  const ProcessGroup g = world();
  Start st(400, 3.0e-6);
  System serial{ProcessGroup()}, dist{g};
  serial.assemble(st.s, st.net, st.law);
  dist.assemble(st.s, st.net, st.law);
  SolverOptions so;
  auto direct = make_linear_solver(so);
  direct->set_matrix(serial.a.matrix());
  Eigen::VectorXd x_ref;
  direct->solve(serial.F, x_ref);
  so.backend = "petsc";
  so.rtol = 1e-12;
  auto solver = make_linear_solver(so, g);
  solver->set_matrix(dist.a.matrix());
  Eigen::VectorXd x;
  const SolveReport rep = solver->solve(dist.F, x);
  EXPECT_GT(rep.iterations, 0);
  ASSERT_EQ(x.size(), x_ref.size());
  EXPECT_LT((x - x_ref).norm() / x_ref.norm(), 1e-8);
  EXPECT_EQ(spread_over_ranks(g, x), 0.0);
  // New values in the same pattern (the values are copied into PETSc's matrix and must follow).
  for (double& v : dist.a.matrix().val) v *= 2.0;
  solver->set_matrix(dist.a.matrix());
  solver->solve(dist.F, x);
  EXPECT_LT((2.0 * x - x_ref).norm() / x_ref.norm(), 1e-8);
}

// The matrix-free operator of a rank (its contacts' blocks, local numbering: owned nodes, then the
// ghosts) gives the rank's rows of the serially assembled, pinned K·x.
TEST(Distributed, MatrixFreeOperatorGivesTheOwnedRows) {
  const ProcessGroup g = world();
  Start st(400, 3.0e-6);
  System serial{ProcessGroup()}, dist{g};
  dist.a.set_record_operator(true);
  serial.assemble(st.s, st.net, st.law);
  dist.assemble(st.s, st.net, st.law);
  const CsrMatrix& K = serial.a.matrix();
  const ContactOperator& op = dist.a.contact_operator();
  const NodeRange own = dist.a.owned();
  ASSERT_EQ(op.owned_dofs(), 3 * own.size());
  if (g.size() > 1) EXPECT_GT(g.sum(long(op.ghosts().size())), 0L);  // contacts across ranks
  Eigen::VectorXd x(K.n), y;
  for (int k = 0; k < K.n; ++k) x[k] = std::sin(0.37 * k + 1.0);
  K.multiply(x, y);
  std::vector<double> xw(std::size_t(op.n_dofs())), yw(xw.size());
  for (int k = 0; k < op.owned_dofs(); ++k) xw[std::size_t(k)] = x[3 * own.begin + k];
  for (std::size_t q = 0; q < op.ghosts().size(); ++q)
    for (int k = 0; k < 3; ++k) xw[std::size_t(op.owned_dofs()) + 3 * q + std::size_t(k)] = x[3 * op.ghosts()[q] + k];
  op.multiply(xw.data(), yw.data());
  double diff = 0.0;
  for (int k = 0; k < op.owned_dofs(); ++k) diff = std::max(diff, std::abs(yw[std::size_t(k)] - y[3 * own.begin + k]));
  EXPECT_LT(g.max(diff), 1e-13 * y.cwiseAbs().maxCoeff());
}

// PETSc on the group solves the same system with the matrix-free operator (ghost values scattered
// from their owners) as with the assembled parallel matrix.
TEST(Distributed, MatrixFreeSolveAgreesWithTheAssembledOne) {
  const ProcessGroup g = world();
  Start st(400, 3.0e-6);
  std::vector<Eigen::VectorXd> V;
  for (bool mf : {false, true}) {
    SolverOptions so;
    so.backend = "petsc";
    so.rtol = 1e-12;
    so.matrix_free = mf;
    auto solver = std::make_unique<PetscSolver>(so, g);
    PetscSolver* raw = solver.get();
    QuasiStaticSinterer q{st.law, StepControl{}, std::move(solver), g};
    Eigen::VectorXd v;
    const StepRecord r = q.solve_velocities(st.s, st.net, v);
    EXPECT_LT(r.residual, 1e-6);
    if (mf) EXPECT_GT(raw->operator_products(), 3L * r.iterations);
    else EXPECT_EQ(raw->operator_products(), 0);
    V.push_back(v);
  }
  EXPECT_LT((V[1] - V[0]).norm(), 1e-8 * V[0].norm());
  EXPECT_EQ(spread_over_ranks(g, V[1]), 0.0);
}

// Fewer particles than ranks: with 3 ranks and 2 particles rank 0 owns nothing and the solve
// still agrees with CHOLMOD (two particles bonded to each other and to the bottom plane).
TEST(Distributed, ARankWithNoParticleTakesPart) {
  const ProcessGroup g = world();
  Sample s;
  s.box.lx = s.box.ly = 2e-6;
  s.box.top_z = 3e-6;
  s.box.periodic_xy = false;
  s.p.add(0, Vec3(1.0e-6, 1.0e-6, 0.24e-6), 0.25e-6, 0, 0, 0);
  s.p.add(1, Vec3(1.1e-6, 1.0e-6, 0.70e-6), 0.25e-6, 0, 0, 0);
  ContactNetwork net;
  net.add(ContactKind::Bottom, 0, -1, 1e-16, 0.0);
  net.add(ContactKind::Pair, 0, 1, 1e-16, 0.0);
  net.add(ContactKind::Bottom, 1, -1, 1e-16, 0.0);  // keeps the pair from rotating freely
  SinteringLaw law{SinteringParams{}};
  System serial{ProcessGroup()}, dist{g};
  serial.assemble(s, net, law);
  dist.assemble(s, net, law);
  if (g.size() >= 3) EXPECT_EQ(g.sum(long(dist.a.matrix().rows() == 0 ? 1 : 0)), 1L) << "one rank holds no row";
  SolverOptions so;
  auto direct = make_linear_solver(so);
  direct->set_matrix(serial.a.matrix());
  Eigen::VectorXd x_ref, x;
  direct->solve(serial.F, x_ref);
  so.backend = "petsc";
  so.rtol = 1e-12;
  auto solver = make_linear_solver(so, g);
  solver->set_matrix(dist.a.matrix());
  solver->solve(dist.F, x);
  EXPECT_LT((x - x_ref).norm(), 1e-8 * x_ref.norm());
  EXPECT_EQ(spread_over_ranks(g, x), 0.0);
}

// Sintering steps on the group follow serial steps (CHOLMOD) to the solver tolerance, and all
// ranks advance the very same state.
TEST(Distributed, SinteringStepsFollowTheSerialSteps) {
  const ProcessGroup g = world();
  Start a(400, 3.0e-6), b(400, 3.0e-6);
  StepControl ctl;
  QuasiStaticSinterer serial{a.law, ctl, make_linear_solver(SolverOptions{})};
  QuasiStaticSinterer dist{b.law, ctl, make_linear_solver(tight_petsc(), g), g};
  for (int k = 0; k < 5; ++k) {
    serial.step(a.s, a.net, 0.0);
    dist.step(b.s, b.net, 0.0);
  }
  ASSERT_EQ(a.net.size(), b.net.size());
  double dx = 0.0;
  Eigen::VectorXd flat(3 * Eigen::Index(b.s.p.size()));
  for (std::size_t k = 0; k < a.s.p.size(); ++k) {
    dx = std::max(dx, (a.s.p.x[k] - b.s.p.x[k]).norm());
    flat.segment<3>(3 * Eigen::Index(k)) = b.s.p.x[k];
  }
  EXPECT_LT(dx, 1e-6 * a.s.mean_radius());
  EXPECT_NEAR(b.s.time, a.s.time, 1e-6 * a.s.time);
  EXPECT_EQ(spread_over_ranks(g, flat), 0.0);
}

// The porosity of a step, measured with each rank marking a slab of the voxel layers, is the
// serial one exactly (the same integer counts), for the whole sample and for layer sub-regions.
TEST(Distributed, PorosityOfASlabPerRankIsTheSerialOne) {
  const ProcessGroup g = world();
  Start st(400, 3.0e-6);
  PorosityMeter serial, dist;
  dist.set_group(g);
  const double voxel = 2.0 * st.s.mean_radius() / 10.0;
  const Region whole = measuring_region(st.s, 0.0, 0.0);
  Region lower = whole;
  lower.hi.z() = 0.37 * whole.hi.z();
  for (const Region& r : {whole, lower}) {
    const double e = serial.porosity(st.s, r, voxel), ed = dist.porosity(st.s, r, voxel);
    EXPECT_GT(e, 0.2);
    EXPECT_LT(e, 0.8);
    EXPECT_EQ(ed, e);
  }
  const auto& layers = dist.solid_per_layer(st.s, whole, 30, 30, 7);  // 7 layers: uneven slabs
  EXPECT_EQ(layers, serial.solid_per_layer(st.s, whole, 30, 30, 7));
}

namespace {
/// Expects report b (of a distributed analysis) to be a (of the serial one): counts and porosities
/// exactly, sums to 1e-12.
void expect_report_is(const MicrostructureReport& b, const MicrostructureReport& a) {
  ASSERT_GT(a.pair_contacts, 100);
  EXPECT_EQ(b.particles, a.particles);
  EXPECT_EQ(b.particles_in_region, a.particles_in_region);
  EXPECT_EQ(b.porosity, a.porosity);
  EXPECT_EQ(b.porosity_error, a.porosity_error);
  ASSERT_EQ(b.profile.size(), a.profile.size());
  for (std::size_t k = 0; k < a.profile.size(); ++k) EXPECT_EQ(b.profile[k].porosity, a.profile[k].porosity);
  ASSERT_EQ(b.layers.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(b.layers[k].porosity, a.layers[k].porosity);
    EXPECT_EQ(b.layers[k].particles, a.layers[k].particles);
  }
  EXPECT_EQ(b.pair_contacts, a.pair_contacts);
  EXPECT_EQ(b.plane_contacts, a.plane_contacts);
  EXPECT_EQ(b.coordination_histogram, a.coordination_histogram);
  EXPECT_EQ(b.mean_coordination, a.mean_coordination);
  EXPECT_EQ(b.mean_coordination_all, a.mean_coordination_all);
  auto near = [](double x, double y) { return std::abs(x - y) <= 1e-12 * std::abs(y); };
  EXPECT_GT(a.tpb_total, 0.0);
  EXPECT_GT(a.tpb_active, 0.0);
  EXPECT_PRED2(near, b.pore_surface, a.pore_surface);
  EXPECT_PRED2(near, b.tpb_total, a.tpb_total);
  EXPECT_PRED2(near, b.tpb_active, a.tpb_active);
  EXPECT_PRED2(near, b.electronic_fraction, a.electronic_fraction);
  EXPECT_PRED2(near, b.e11_coordination, a.e11_coordination);
  EXPECT_PRED2(near, b.mean_bond_radius, a.mean_bond_radius);
  EXPECT_PRED2(near, b.std_bond_radius, a.std_bond_radius);
  EXPECT_PRED2(near, b.mean_a_over_r, a.mean_a_over_r);
  ASSERT_EQ(b.pairs.size(), a.pairs.size());
  for (std::size_t k = 0; k < a.pairs.size(); ++k) {
    EXPECT_EQ(b.pairs[k].contacts, a.pairs[k].contacts);
    EXPECT_PRED2(near, b.pairs[k].mean_bond_radius, a.pairs[k].mean_bond_radius);
    if (a.pairs[k].electronic_ionic) EXPECT_PRED2(near, b.pairs[k].tpb_density, a.pairs[k].tpb_density);
  }
  ASSERT_EQ(b.percolation.size(), a.percolation.size());
  for (std::size_t k = 0; k < a.percolation.size(); ++k) {
    const PhasePercolation &x = b.percolation[k], &y = a.percolation[k];
    EXPECT_EQ(x.particles, y.particles);
    EXPECT_EQ(x.clusters, y.clusters);
    EXPECT_EQ(x.largest_cluster, y.largest_cluster);
    EXPECT_EQ(x.spanning_clusters, y.spanning_clusters);
    EXPECT_PRED2(near, x.volume, y.volume);
    EXPECT_PRED2(near, x.largest_fraction, y.largest_fraction);
    EXPECT_NEAR(x.spanning_fraction, y.spanning_fraction, 1e-12);
    EXPECT_NEAR(x.bottom_fraction, y.bottom_fraction, 1e-12);
    EXPECT_NEAR(x.top_fraction, y.top_fraction, 1e-12);
  }
}
}  // namespace

// The analysis split over the ranks (voxel layers by slabs, particle and bond sums by owner) gives
// every rank the serial report: the same counts and porosities exactly, the summed metrics to
// rounding; on a sintered two-layer sample with a pore former, both with and without its network
// (a green state's bonds are the geometric overlaps).
TEST(Distributed, AnalysisOnTheGroupIsTheSerialAnalysis) {
  const ProcessGroup g = world();
  Start st(400, 3.0e-6);
  Sample& s = st.s;
  const MaterialTable mats = test::materials_with_pore_former();
  for (std::size_t k = 0; k < s.p.size(); ++k) {
    s.p.layer[k] = s.p.x[k].z() > 0.5 * s.box.top_z ? 1 : 0;
    if (k % 23 == 0) s.p.material[k] = 2;  // pore former
  }
  AnalysisSettings set;
  set.lateral_margin = 0.5;
  const GreenReference green = green_reference(s, mats, set), green_d = green_reference(s, mats, set, g);
  EXPECT_EQ(green_d.porosity, green.porosity);
  for (const ContactNetwork* net : {static_cast<const ContactNetwork*>(&st.net), static_cast<const ContactNetwork*>(nullptr)}) {
    const ContactNetwork none;
    const ContactNetwork& n = net ? *net : none;
    const MicrostructureReport a = analyze_microstructure(s, n, mats, set, &green);
    const MicrostructureReport b = analyze_microstructure(s, n, mats, set, &green, g);
    expect_report_is(b, a);
  }
}

namespace {
/// The analysis of a whole sample, and of its shares (ghosts within 3 largest radii), with the share.
struct BothReports {
  MicrostructureReport serial, shared;
  Sample share;
};
BothReports analyse_both(const Sample& s, const ContactNetwork& net, const MaterialTable& mats,
                         const AnalysisSettings& set, const GreenReference& green, const ProcessGroup& g) {
  BothReports r;
  r.serial = analyze_microstructure(s, net, mats, set, &green);
  ContactNetwork share_net;
  make_share(s, net, g, 3.0 * s.max_radius(), r.share, share_net);
  r.shared = analyze_microstructure(r.share, share_net, mats, set, &green, g);
  return r;
}

/// Two layers (the lower and upper half), every 23rd particle a pore former (material 2), two species.
void label_for_analysis(Sample& s) {
  for (std::size_t k = 0; k < s.p.size(); ++k) {
    s.p.layer[k] = s.p.x[k].z() > 0.5 * s.box.top_z ? 1 : 0;
    if (k % 23 == 0) s.p.material[k] = 2;  // pore former
    s.p.species[k] = int(k % 3 == 0);
  }
}
}  // namespace

// The analysis of shares of a distributed sample (each rank its own particles, their ghosts and
// contacts; no rank holds the whole) gives every rank the serial report of the whole sample: the
// counts and porosities exactly, the clusters (joined across the ranks) with the serial sizes and
// flags, the sums to rounding; with and without the network, under a plate and free at the top and
// bottom (the column surfaces, merged across the ranks).
TEST(Distributed, AnalysisOfSharesIsTheSerialAnalysis) {
  const ProcessGroup g = world();
  Start st(400, 3.0e-6);
  Sample& s = st.s;
  s.box.periodic_xy = false;
  const MaterialTable mats = test::materials_with_pore_former();
  label_for_analysis(s);
  AnalysisSettings set;
  set.lateral_margin = 0.5;
  for (const bool free : {false, true}) {
    s.box.top = free ? TopMode::Free : TopMode::Plate;
    s.box.bottom_free = free;
    for (const ContactNetwork* net : {static_cast<const ContactNetwork*>(&st.net), static_cast<const ContactNetwork*>(nullptr)}) {
      const ContactNetwork none;
      const ContactNetwork& n = net ? *net : none;
      const GreenReference green = green_reference(s, mats, set);
      const BothReports both = analyse_both(s, n, mats, set, green, g);
      const MicrostructureReport &a = both.serial, &b = both.shared;
      const Sample& sh = both.share;
      expect_report_is(b, a);
      EXPECT_NEAR(b.height, a.height, 1e-13 * a.height) << "free " << free;
      EXPECT_EQ(b.extent_x, a.extent_x);
      EXPECT_NEAR(b.mean_diameter, a.mean_diameter, 1e-14 * a.mean_diameter);
      EXPECT_NEAR(b.small_diameter, a.small_diameter, 1e-14 * a.small_diameter);
      const GreenReference gb = green_reference(sh, mats, set, g);
      EXPECT_EQ(gb.porosity, green.porosity);
      EXPECT_NEAR(gb.column_height, green.column_height, 1e-13 * green.column_height);
    }
  }
}

// The same for a green state (periodic in x and y, no network: the contacts are the overlaps):
// the ghosts of a share include the images across the periodic boundaries, so that the pairs across
// them, the clusters they join and the voxels the spheres reach there are the serial ones (the
// sample is 12 x 12 x 7 mean diameters, so that each rank's part spans only some of x or y).
TEST(Distributed, AnalysisOfPeriodicSharesIsTheSerialAnalysis) {
  const ProcessGroup g = world();
  Sample s = test::packed(1000, 6.0e-6, 7);  // wide and flat: the ranks' parts do not span x or y
  ASSERT_TRUE(s.box.periodic_xy);
  s.p.reorder(spatial_order(s));
  const MaterialTable mats = test::materials_with_pore_former();
  label_for_analysis(s);
  AnalysisSettings set;
  const ContactNetwork none;
  const GreenReference green = green_reference(s, mats, set);
  const BothReports both = analyse_both(s, none, mats, set, green, g);
  const MicrostructureReport &a = both.serial, &b = both.shared;
  const Sample& sh = both.share;
  expect_report_is(b, a);
  EXPECT_NEAR(b.height, a.height, 1e-13 * a.height);
  EXPECT_EQ(b.extent_x, a.extent_x);
  const GreenReference gb = green_reference(sh, mats, set, g);
  EXPECT_EQ(gb.porosity, green.porosity);
  // Pairs across the periodic boundaries are there: without their images the ghosts would miss them.
  long across = 0;
  for (std::size_t i = 0; i < s.p.size(); ++i)
    for (std::size_t j = i + 1; j < s.p.size(); ++j) {
      const Vec3 d = s.p.x[j] - s.p.x[i];
      const double rr = s.p.radius[i] + s.p.radius[j];
      if (std::abs(d.x()) > 0.5 * s.box.lx || std::abs(d.y()) > 0.5 * s.box.ly) {
        Vec3 m = d;
        m.x() -= s.box.lx * std::round(m.x() / s.box.lx);
        m.y() -= s.box.ly * std::round(m.y() / s.box.ly);
        across += m.norm() < rr;
      }
    }
  EXPECT_GT(across, 20);
}

namespace {
/// Expects got to hold exactly want's contacts, in want's order.
void expect_same_network(const ContactNetwork& got, const ContactNetwork& want) {
  ASSERT_EQ(got.size(), want.size());
  EXPECT_EQ(got.i, want.i);
  EXPECT_EQ(got.j, want.j);
  EXPECT_EQ(got.kind, want.kind);
  EXPECT_EQ(got.a2, want.a2);
  EXPECT_EQ(got.h, want.h);
}

/// Reads a snapshot and expects exactly (s, net, mats, meta) in it.
void expect_snapshot_holds(const std::string& file, const Sample& s, const ContactNetwork& net,
                           const MaterialTable& mats, const SnapshotMeta& meta) {
  Sample r;
  ContactNetwork rn;
  MaterialTable rm;
  SnapshotMeta rmeta;
  read_snapshot(file, r, rn, rm, rmeta);
  EXPECT_EQ(rmeta.label, meta.label);
  EXPECT_EQ(rmeta.porosity, meta.porosity);
  EXPECT_EQ(r.step, s.step);
  EXPECT_EQ(r.time, s.time);
  EXPECT_EQ(r.box.top_z, s.box.top_z);
  EXPECT_EQ(r.p.id, s.p.id);
  EXPECT_EQ(r.p.x, s.p.x);
  EXPECT_EQ(r.p.radius, s.p.radius);
  EXPECT_EQ(r.p.material, s.p.material);
  EXPECT_EQ(r.p.species, s.p.species);
  EXPECT_EQ(r.p.layer, s.p.layer);
  expect_same_network(rn, net);
  ASSERT_EQ(rm.size(), mats.size());
  for (std::size_t k = 0; k < mats.size(); ++k) EXPECT_EQ(rm.items[k].density, mats.items[k].density);
}
}  // namespace

// A snapshot written collectively (parallel HDF5: each rank its own particles and a share of the
// contacts) holds the whole state, read back serially on every rank; also a state with fewer
// particles than ranks (ranks that write nothing) and one without contacts. A write that fails
// (no such folder) throws on every rank and leaves no file.
TEST(Distributed, CollectiveSnapshotHoldsTheWholeState) {
  const ProcessGroup g = world();
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(SINTER_TEST_TMP) / ("collective_np" + std::to_string(g.size()));
  if (g.writer()) {
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  g.barrier();
  Start st(400, 3.0e-6);
  const MaterialTable mats = test::two_materials();
  SnapshotMeta meta;
  meta.stage = "sintering";
  meta.label = "collective";
  meta.porosity = 0.4321;
  Sample one;  // one particle: every rank but the last writes no particle
  one.box = st.s.box;
  one.p.add(7, Vec3(1e-6, 1e-6, 0.2e-6), 0.25e-6, 1, 1, 0);
  ContactNetwork one_net;
  one_net.add(ContactKind::Bottom, 0, -1, 1e-16, 1e-9);
  const std::string a = (dir / "a.h5").string(), b = (dir / "b.h5").string(), c = (dir / "c.h5").string();
  write_snapshot(a, st.s, st.net, mats, meta, g);
  write_snapshot(b, one, one_net, mats, meta, g);
  write_snapshot(c, st.s, ContactNetwork{}, mats, meta, g);
  g.barrier();
  expect_snapshot_holds(a, st.s, st.net, mats, meta);
  expect_snapshot_holds(b, one, one_net, mats, meta);
  expect_snapshot_holds(c, st.s, ContactNetwork{}, mats, meta);
  const std::string bad = (dir / "missing" / "d.h5").string();
  EXPECT_THROW(write_snapshot(bad, st.s, st.net, mats, meta, g), IoError);
  g.barrier();
  EXPECT_FALSE(fs::exists(bad));
  EXPECT_FALSE(fs::exists(bad + ".tmp"));
}

namespace {
/// Overwrites the first value of row `row` of an int64 dataset of an HDF5 file (a deliberately broken
/// snapshot).
void poke_int64(const std::string& file, const char* dataset, hsize_t row, std::int64_t value) {
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  const hid_t ds = H5Dopen2(f, dataset, H5P_DEFAULT);
  const hid_t space = H5Dget_space(ds);
  hsize_t start[2] = {row, 0}, count[2] = {1, 1};
  H5Sselect_hyperslab(space, H5S_SELECT_SET, start, nullptr, count, nullptr);
  const hid_t mem = H5Screate_simple(1, count, nullptr);
  ASSERT_GE(H5Dwrite(ds, H5T_NATIVE_INT64, mem, space, H5P_DEFAULT, &value), 0);
  H5Sclose(mem);
  H5Sclose(space);
  H5Dclose(ds);
  H5Fclose(f);
}
}  // namespace

// A snapshot read by ranges (each rank its own rows, the contacts routed to the owners of their
// ends, no rank reading the whole) gives, once its ghosts are fetched, the share made from the
// whole state read by every rank, bit for bit: particles, ghosts, contacts in order, the whole's
// mean and largest radius; also for a sample with fewer particles than ranks. A contact naming an
// unknown particle, or an id given twice, throws InputError on every rank.
TEST(Distributed, ASnapshotReadByRangesIsTheShareOfTheWholeState) {
  const ProcessGroup g = world();
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(SINTER_TEST_TMP) / ("ranges_np" + std::to_string(g.size()));
  if (g.writer()) {
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  g.barrier();
  Start st(400, 3.0e-6);
  st.s.box.periodic_xy = false;
  const MaterialTable mats = test::two_materials();
  SnapshotMeta meta;
  meta.stage = "sintering";
  meta.porosity = 0.4321;
  Sample one;
  one.box = st.s.box;
  one.p.add(7, Vec3(1e-6, 1e-6, 0.2e-6), 0.25e-6, 1, 1, 0);
  ContactNetwork one_net;
  one_net.add(ContactKind::Bottom, 0, -1, 1e-16, 1e-9);
  bool permuted = false;
  for (std::size_t k = 0; k < st.s.p.size(); ++k) permuted |= st.s.p.id[k] != std::int64_t(k);
  ASSERT_TRUE(permuted) << "ids should not be the rows (the directory is then exercised)";
  const std::string a = (dir / "a.h5").string(), b = (dir / "b.h5").string();
  write_snapshot(a, st.s, st.net, mats, meta, g);
  write_snapshot(b, one, one_net, mats, meta, g);
  g.barrier();
  for (const std::string& file : {a, b}) {
    Sample whole, ref, got;
    ContactNetwork wnet, rnet, gnet;
    MaterialTable m1, m2;
    SnapshotMeta meta1, meta2;
    read_snapshot(file, whole, wnet, m1, meta1);
    const double halo = 3.0 * whole.max_radius();
    make_share(whole, wnet, g, halo, ref, rnet);
    read_snapshot_part(file, g, got, gnet, m2, meta2);
    EXPECT_EQ(int(got.p.size()), got.share.n_owned);
    complete_share(got, gnet, g, halo);
    EXPECT_EQ(meta2.porosity, meta.porosity);
    EXPECT_EQ(m2.size(), mats.size());
    EXPECT_EQ(got.step, whole.step);
    EXPECT_EQ(got.box.top_z, whole.box.top_z);
    EXPECT_EQ(got.share.n_global, int(whole.p.size()));
    EXPECT_EQ(got.share.owned_begin, ref.share.owned_begin);
    EXPECT_EQ(got.share.n_owned, ref.share.n_owned);
    EXPECT_EQ(got.share.ghost_node, ref.share.ghost_node);
    EXPECT_EQ(got.share.mean_radius, ref.share.mean_radius);
    EXPECT_NEAR(got.share.mean_radius, whole.mean_radius(), 1e-14 * whole.mean_radius());
    EXPECT_EQ(got.share.max_radius, whole.max_radius());
    EXPECT_EQ(got.p.id, ref.p.id);
    EXPECT_EQ(got.p.x, ref.p.x);
    EXPECT_EQ(got.p.radius, ref.p.radius);
    EXPECT_EQ(got.p.material, ref.p.material);
    EXPECT_EQ(got.p.species, ref.p.species);
    EXPECT_EQ(got.p.layer, ref.p.layer);
    EXPECT_EQ(gnet.i, rnet.i);
    EXPECT_EQ(gnet.j, rnet.j);
    EXPECT_EQ(gnet.kind, rnet.kind);
    EXPECT_EQ(gnet.a2, rnet.a2);
    EXPECT_EQ(gnet.h, rnet.h);
    EXPECT_EQ(whole_contacts(got, gnet, g), long(wnet.size()));
  }
  // A periodic green state read by ranges (each rank its own particles, no ghosts) gives the whole
  // sample's green reference.
  {
    Sample green = st.s;
    green.box.periodic_xy = true;
    const std::string gfile = (dir / "green.h5").string();
    SnapshotMeta gm;
    gm.stage = "green";
    write_snapshot(gfile, green, ContactNetwork{}, mats, gm, g);
    g.barrier();
    AnalysisSettings set;
    const GreenReference want = green_reference(green, mats, set);
    Sample part;
    ContactNetwork none;
    MaterialTable m;
    SnapshotMeta mt;
    read_snapshot_part(gfile, g, part, none, m, mt);
    const GreenReference got = green_reference(part, m, set, g);
    EXPECT_EQ(got.porosity, want.porosity);
    EXPECT_EQ(got.height, want.height);
    EXPECT_EQ(got.extent_x, want.extent_x);
    EXPECT_NEAR(got.column_height, want.column_height, 1e-13 * want.column_height);
  }
  // Broken copies: the last contact names particle 999999; the last particle has the first one's id.
  const std::string c = (dir / "c.h5").string(), d = (dir / "d.h5").string();
  if (g.writer()) {
    fs::copy_file(a, c);
    fs::copy_file(a, d);
    poke_int64(c, "contacts/pair", st.net.size() - 1, 999999);
    poke_int64(d, "particles/id", st.s.p.size() - 1, st.s.p.id[0]);
  }
  g.barrier();
  for (const std::string& file : {c, d}) {
    Sample s;
    ContactNetwork net;
    MaterialTable m;
    SnapshotMeta mt;
    EXPECT_THROW(read_snapshot_part(file, g, s, net, m, mt), InputError) << file;
  }
}

// The packing split over the ranks (each relaxes its own particles with ghosts of the others', sums
// each particle's corrections in the serial order) returns the serial packing bit for bit, on every
// rank: a two-layer stack with a pore former in the upper layer, with plain Jacobi and with
// momentum; placed sequentially (every rank places the whole), or tile by tile (each rank its own
// tiles: ~5 particles each, 2 x 2 x 18 tiles, so every rank has many and the placement of each
// checks the others' neighbour tiles, periodic ones included; or one tile for
// the whole, so that all but one rank place nothing and start the relaxation without particles).
TEST(Distributed, PackingIsTheSerialPackingBitForBit) {
  const ProcessGroup g = world();
  const MaterialTable mats = test::materials_with_pore_former();
  Layer lower = test::nio_ysz_layer(), upper = test::nio_ysz_layer();
  lower.particles = 300;
  upper.particles = 250;
  Species pf = upper.species[0];
  pf.name = "PF";
  pf.material = 2;
  pf.diameter = 0.8e-6;
  pf.volume_fraction = 0.2;
  upper.species[0].volume_fraction = 0.45;
  upper.species.push_back(pf);
  PackingSettings set;
  set.lx = set.ly = 3.0e-6;
  set.seed = 11;
  struct Variant {
    Placement placement;
    long per_tile;
    double momentum;
  };
  for (const Variant& v : {Variant{Placement::Sequential, 0, 0.0}, Variant{Placement::Sequential, 0, 0.5},
                           Variant{Placement::Tiled, 5, 0.0}, Variant{Placement::Tiled, 5, 0.5},
                           Variant{Placement::Tiled, 100000, 0.0}}) {
    set.placement = v.placement;
    set.tile_particles = v.per_tile;
    set.momentum = v.momentum;
    const std::string what = std::string(v.placement == Placement::Tiled ? "tiled " : "sequential ") +
                             std::to_string(v.per_tile) + ", momentum " + std::to_string(v.momentum);
    PackingReport rs, rd;
    const Sample a = pack_stack({lower, upper}, mats, set, &rs);
    const Sample b = pack_stack({lower, upper}, mats, set, &rd, g);
    ASSERT_EQ(b.p.size(), a.p.size());
    EXPECT_EQ(b.p.x, a.p.x) << what;
    EXPECT_EQ(b.p.id, a.p.id);
    EXPECT_EQ(b.p.radius, a.p.radius);
    EXPECT_EQ(b.p.material, a.p.material);
    EXPECT_EQ(b.p.species, a.p.species);
    EXPECT_EQ(b.p.layer, a.p.layer);
    EXPECT_EQ(b.box.top_z, a.box.top_z);
    EXPECT_EQ(rd.sweeps, rs.sweeps);
    EXPECT_EQ(rd.residual, rs.residual);
    EXPECT_EQ(rd.max_overlap, rs.max_overlap);
    EXPECT_EQ(rd.bonded_pairs, rs.bonded_pairs);
    EXPECT_GT(rs.bonded_pairs, 500);
    Eigen::VectorXd flat(3 * Eigen::Index(b.p.size()));
    for (std::size_t k = 0; k < b.p.size(); ++k) flat.segment<3>(3 * Eigen::Index(k)) = b.p.x[k];
    EXPECT_EQ(spread_over_ranks(g, flat), 0.0);
  }
}

// A fresh run's state without any rank holding the whole: the packing's parts go to their owners
// in the green state's spatial order (pack_stage with sums), then prepare_sintering removes the
// pore formers, sends each particle to its owner in the sintering numbering, fetches the ghosts and
// finds the initial bonds; the result is bit for bit the share of the whole prepared on one process
// (particles, numbering, ghosts, radii, contacts with a² and h), for both placements, with pore
// formers (so that the two orders differ).
TEST(Distributed, PreparedShareOfAPackingIsTheShareOfThePreparedWhole) {
  const ProcessGroup g = world();
  CaseSettings cs = load_case(test::case_path("nio-ysz-pf-small"));
  for (auto& l : cs.layers) l.particles = 700;
  for (const Placement placement : {Placement::Sequential, Placement::Tiled}) {
    cs.packing.placement = placement;
    cs.packing.tile_particles = 40;
    cs.solver.backend = "cholmod";
    Sample whole = pack_stage(cs, nullptr);
    ContactNetwork whole_net;
    prepare_sintering(whole, whole_net, cs, *make_stepper(cs));
    cs.solver.backend = "petsc";
    PackingSums sums;
    Sample green = pack_stage(cs, nullptr, g, &sums, true);
    ASSERT_TRUE(green.share.active);
    EXPECT_EQ(whole_particles(green, g), sums.particles);
    EXPECT_GT(sums.particles, sums.kept);  // pore formers
    // The green share: the owner's rows of the whole packing in its spatial order (as pack_stage
    // orders a whole packing).
    Sample packed = pack_stage(cs, nullptr);
    for (int a = 0; a < green.share.n_owned; ++a) {
      EXPECT_EQ(green.p.id[std::size_t(a)], packed.p.id[std::size_t(green.share.owned_begin + a)]);
      EXPECT_EQ(green.p.x[std::size_t(a)], packed.p.x[std::size_t(green.share.owned_begin + a)]);
    }
    auto stepper = make_stepper(cs, g);
    ContactNetwork net;
    prepare_sintering(green, net, cs, *stepper, g, sums.kept_mean_radius());
    Sample want;
    ContactNetwork want_net;
    make_share(whole, whole_net, g, dynamic_cast<QuasiStaticSinterer&>(*stepper).ghost_halo(green), want, want_net);
    EXPECT_EQ(green.p.id, want.p.id) << int(placement);
    EXPECT_EQ(green.p.x, want.p.x);
    EXPECT_EQ(green.p.radius, want.p.radius);
    EXPECT_EQ(green.p.material, want.p.material);
    EXPECT_EQ(green.p.species, want.p.species);
    EXPECT_EQ(green.p.layer, want.p.layer);
    EXPECT_EQ(green.share.n_global, want.share.n_global);
    EXPECT_EQ(green.share.owned_begin, want.share.owned_begin);
    EXPECT_EQ(green.share.n_owned, want.share.n_owned);
    EXPECT_EQ(green.share.ghost_node, want.share.ghost_node);
    EXPECT_EQ(green.share.mean_radius, want.share.mean_radius);
    EXPECT_EQ(green.share.max_radius, want.share.max_radius);
    EXPECT_FALSE(green.box.periodic_xy);
    EXPECT_EQ(green.box.top, want.box.top);
    EXPECT_EQ(green.box.top_z, want.box.top_z);
    EXPECT_GT(net.size(), 300u);
    expect_same_network(net, want_net);
    // The same from the green snapshot (a run resuming before its first stop, `sinter sinter
    // --from`): each rank reads its rows of it and prepares them with the stored mean radius.
    if (placement == Placement::Tiled) {
      Sample again = pack_stage(cs, nullptr, g, &sums, true);
      SnapshotMeta meta;
      meta.kept_mean_radius = sums.kept_mean_radius();
      namespace fs = std::filesystem;
      const fs::path dir = fs::path(SINTER_TEST_TMP) / ("prepared_share_np" + std::to_string(g.size()));
      if (g.writer()) fs::create_directories(dir);
      g.barrier();
      const std::string file = (dir / "green.h5").string();
      write_snapshot(file, again, ContactNetwork{}, cs.materials, meta, g);
      Sample read;
      ContactNetwork read_net;
      MaterialTable read_mats;
      SnapshotMeta read_meta;
      read_snapshot_part(file, g, read, read_net, read_mats, read_meta);
      EXPECT_EQ(read_meta.kept_mean_radius, meta.kept_mean_radius);
      EXPECT_EQ(read.p.id, again.p.id);
      prepare_sintering(read, read_net, cs, *stepper, g, read_meta.kept_mean_radius);
      EXPECT_EQ(read.p.x, want.p.x);
      EXPECT_EQ(read.share.ghost_node, want.share.ghost_node);
      expect_same_network(read_net, want_net);
    }
  }
}

// New contacts found by the ranks together (the pairs of a range of cells and the plane contacts
// of its particles on each, shared in rank order) are the serial additions in the serial order,
// on every rank: from an empty network of a green packing (with the top plate) and from a
// network that already holds every other contact.
TEST(Distributed, ContactSearchOnTheGroupAddsTheSerialContacts) {
  const ProcessGroup g = world();
  Sample s = test::packed(600, 3.0e-6, 7);
  s.box.periodic_xy = false;
  s.box.top = TopMode::Plate;
  s.box.top_z -= 0.02 * s.mean_radius();  // some particles touch the plate
  auto bond = [](const ContactGeometry& geo, bool) { return 4.0 * geo.r_star * geo.h; };
  ContactDetector ds, dd;
  ContactNetwork a, b;
  const int added = add_new_contacts(s, a, ds, bond), added_d = add_new_contacts(s, b, dd, bond, g);
  ASSERT_GT(added, 1000);
  EXPECT_EQ(added_d, added);
  ContactNetwork half_a, half_b;  // every other contact already known
  for (std::size_t c = 0; c < a.size(); c += 2) {
    half_a.add(a.kind[c], a.i[c], a.j[c], a.a2[c], a.h[c]);
    half_b.add(a.kind[c], a.i[c], a.j[c], a.a2[c], a.h[c]);
  }
  EXPECT_EQ(add_new_contacts(s, half_b, dd, bond, g), add_new_contacts(s, half_a, ds, bond));
  expect_same_network(b, a);
  expect_same_network(half_b, half_a);
  long top = 0;
  for (auto k : a.kind) top += k == ContactKind::Top;
  EXPECT_GT(top, 0);
}

// The reduction on the group (Newton systems split by rows, energies and residual norms reduced
// over the ranks) reaches the equilibrium of the serial reduction with CHOLMOD: the Newton
// tolerance, not the split, sets the answer (as Reduction.BackendsReachTheSameEquilibrium).
TEST(Distributed, ReductionReachesTheSerialEquilibrium) {
  const ProcessGroup g = world();
  const Sample s = test::jittered_cluster(5, 3);
  const ContactNetwork net = test::bond_overlaps(s);
  const MaterialTable mats = test::nio_ysz_elastic(std::numeric_limits<double>::infinity());
  ReductionSettings set;
  set.material = 0;
  set.increments = 4;
  std::vector<std::vector<Vec3>> x;
  std::vector<double> energy, assembled;
  for (bool distributed : {false, true}) {
    SolverOptions so;
    so.rtol = 1e-2;  // as the pipeline runs reduction (linear_rtol)
    if (distributed) so.backend = "petsc";
    const ProcessGroup group = distributed ? g : ProcessGroup();
    Reducer red(s, net, mats, set, make_linear_solver(so, group), group);
    IncrementRecord rec;
    for (int k = 1; k <= 4; ++k) rec = red.advance_to(0.41 * k / 4);
    EXPECT_LE(rec.residual, 1e-8) << (distributed ? "distributed" : "serial");
    EXPECT_EQ(rec.cutbacks, 0);
    x.push_back(red.sample().p.x);
    energy.push_back(red.energy());
    assembled.push_back(red.assembled_energy());
  }
  // Each contact's energy counted once, whichever rank evaluates it (an equilibrium: the states'
  // 1e-7 R difference changes the energy at second order only).
  EXPECT_GT(energy[0], 0.0);
  EXPECT_NEAR(energy[1], energy[0], 1e-9 * energy[0]);
  EXPECT_NEAR(assembled[1], energy[0], 1e-9 * energy[0]);
  EXPECT_NEAR(assembled[0], energy[0], 1e-12 * energy[0]);
  double diff = 0.0;
  Eigen::VectorXd flat(3 * Eigen::Index(s.p.size()));
  for (std::size_t k = 0; k < s.p.size(); ++k) {
    diff = std::max(diff, (x[1][k] - x[0][k]).norm());
    flat.segment<3>(3 * Eigen::Index(k)) = x[1][k];
  }
  EXPECT_LT(diff, 1e-7 * test::kClusterRadius);
  EXPECT_GT(diff, 0.0) << "the two runs should differ by the solver tolerance, not be the same run";
  EXPECT_EQ(spread_over_ranks(g, flat), 0.0);
}

// The interfaces between the layers of a share's whole sample (found from the band where two layers
// interpenetrate, not from every centre) are the serial ones exactly: layers cleanly apart, mixed
// over a band, one layer missing, a layer of one particle, some particles skipped (pore formers).
// So is the porosity from the particles' volumes.
TEST(Distributed, LayerInterfacesOfSharesAreTheSerialOnes) {
  const ProcessGroup g = world();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (const double mix : {0.0, 0.05, 0.3}) {
    for (const int variant : {0, 1, 2}) {
      Sample whole;
      whole.box.periodic_xy = false;
      for (int k = 0; k < 600; ++k) {
        const double z = 10e-6 * u(rng);
        int layer = std::clamp(int(std::floor(3.0 * z / 10e-6 + mix * (2.0 * u(rng) - 1.0) * 3.0)), 0, 2);
        if (variant == 1 && layer == 1) layer = 2;  // no layer 1
        if (variant == 2) layer = k == 300 ? 1 : (layer == 1 ? 0 : layer);  // layer 1 of one particle
        whole.p.add(k, Vec3(1e-6 * u(rng), 1e-6 * u(rng), z), 0.2e-6, 0, 0, layer);
      }
      std::vector<bool> skip(whole.p.size());
      for (std::size_t k = 0; k < skip.size(); ++k) skip[k] = k % 17 == 0;
      const std::vector<double> want = layer_interfaces(whole, skip);
      Sample sh;
      ContactNetwork net;
      make_share(whole, ContactNetwork{}, g, 0.5e-6, sh, net);
      std::vector<bool> local_skip(sh.p.size());
      for (std::size_t a = 0; a < sh.p.size(); ++a)
        local_skip[a] = skip[std::size_t(sh.share.global_node(int(a), int(sh.p.size())))];
      EXPECT_EQ(layer_interfaces(sh, local_skip, g), want) << "mix " << mix << " variant " << variant;
      ASSERT_EQ(want.size(), 2u);
      // The porosity from the particles' volumes of the shares, each counting its own particles,
      // is the serial one bit for bit (integer sums).
      Region r;
      r.lo = Vec3(0.2e-6, 0.1e-6, 1e-6);
      r.hi = Vec3(0.9e-6, 1.0e-6, 7e-6);
      const double ev = particle_volume_porosity(whole, r, skip);
      EXPECT_LT(ev, 0.5);  // it holds particles (here more than fill it: the spheres overlap a lot)
      EXPECT_EQ(particle_volume_porosity(sh, r, local_skip, g), ev) << "mix " << mix << " variant " << variant;
    }
  }
}

// The reduction of a distributed sample, each rank holding its share (own particles, ghosts, the
// bonds and contacts of its own particles; clusters joined across ranks and anchored at their
// lowest id, ghosts' displacements from their owners), reaches the serial equilibrium and counts:
// with unbreakable bonds, and with bonds that break (loose particles, new contacts).
TEST(Distributed, ReductionOfSharesReachesTheSerialEquilibrium) {
  const ProcessGroup g = world();
  for (const double strength : {std::numeric_limits<double>::infinity(), 60e6}) {
    Sample s = test::jittered_cluster(7, 3);
    s.box.periodic_xy = false;
    // Ids not in the particles' order: the lowest (a cluster's anchor) lies in the middle, near the
    // boundary between the ranks' particles, where it is a ghost on another rank.
    for (std::size_t k = 0; k < s.p.size(); ++k) s.p.id[k] = std::int64_t((k * 37 + 170) % s.p.size());
    const ContactNetwork net = test::bond_overlaps(s);
    const MaterialTable mats = test::nio_ysz_elastic(strength);
    ReductionSettings set;
    set.material = 0;
    set.increments = 4;
    SolverOptions so;
    so.rtol = 1e-2;
    Reducer serial(s, net, mats, set, make_linear_solver(so, ProcessGroup()));
    Sample sh;
    ContactNetwork shn;
    make_share(s, net, g, Reducer::ghost_halo(s), sh, shn);
    so.backend = "petsc";
    Reducer dist(sh, shn, mats, set, make_linear_solver(so, g), g);
    AnalysisSettings an;
    an.lateral_margin = 0.5;
    for (int k = 1; k <= 4; ++k) {
      const IncrementRecord a = serial.advance_to(0.41 * k / 4), b = dist.advance_to(0.41 * k / 4);
      EXPECT_LE(b.residual, 1e-8);
      EXPECT_EQ(b.bonds_broken, a.bonds_broken) << "increment " << k;
      EXPECT_EQ(b.contacts_gained, a.contacts_gained) << "increment " << k;
      // The reduced state as the analysis sees it, on the shares and whole.
      const MicrostructureReport ra = analyze_microstructure(serial.sample(), serial.network(), mats, an);
      const MicrostructureReport rb = analyze_microstructure(dist.sample(), dist.network(), mats, an, nullptr, g);
      EXPECT_NEAR(rb.height, ra.height, 1e-6 * ra.height) << "increment " << k;
      {  // every ghost is its owner's copy, bit for bit (positions and radii)
        const Sample& x = dist.sample();
        std::vector<double> mine;
        for (int q = 0; q < x.share.n_owned; ++q)
          mine.insert(mine.end(), {double(x.share.owned_begin + q), x.p.x[std::size_t(q)].x(), x.p.x[std::size_t(q)].y(),
                                   x.p.x[std::size_t(q)].z(), x.p.radius[std::size_t(q)]});
        const std::vector<double> all = g.all_of(mine);
        std::vector<std::array<double, 4>> by_node(x.share.n_global);
        for (std::size_t q = 0; q + 4 < all.size(); q += 5) by_node[std::size_t(all[q])] = {all[q + 1], all[q + 2], all[q + 3], all[q + 4]};
        long off = 0;
        for (int q = x.share.n_owned; q < int(x.p.size()); ++q) {
          const auto& o = by_node[std::size_t(x.share.ghost_node[std::size_t(q - x.share.n_owned)])];
          off += o[0] != x.p.x[std::size_t(q)].x() || o[1] != x.p.x[std::size_t(q)].y() || o[2] != x.p.x[std::size_t(q)].z() ||
                 o[3] != x.p.radius[std::size_t(q)];
        }
        EXPECT_EQ(g.sum(off), 0L) << "increment " << k;
      }
      EXPECT_NEAR(rb.porosity, ra.porosity, 1e-6) << "increment " << k;
      EXPECT_EQ(rb.pair_contacts, ra.pair_contacts) << "increment " << k;
    }
    const ReductionCounts a = serial.counts(), b = dist.counts();
    EXPECT_EQ(b.bonds, a.bonds);
    EXPECT_EQ(b.bonds_broken, a.bonds_broken);
    EXPECT_EQ(b.contacts, a.contacts);
    EXPECT_EQ(b.touching, a.touching);
    EXPECT_EQ(b.loose, a.loose);
    EXPECT_EQ(b.detached_clusters, a.detached_clusters);
    EXPECT_EQ(b.largest_cluster, a.largest_cluster);
    if (std::isfinite(strength)) {
      EXPECT_GT(a.bonds_broken, 0);
      EXPECT_GT(a.contacts, 0);
    }
    double diff = 0.0;
    const Sample& x = dist.sample();
    for (int q = 0; q < int(x.p.size()); ++q) {  // own particles and ghosts alike
      const int G = x.share.global_node(q, int(x.p.size()));
      diff = std::max(diff, (x.p.x[std::size_t(q)] - serial.sample().p.x[std::size_t(G)]).norm());
      EXPECT_EQ(x.p.radius[std::size_t(q)], serial.sample().p.radius[std::size_t(G)]);
    }
    EXPECT_LT(g.max(diff), 1e-7 * test::kClusterRadius) << "strength " << strength;
    EXPECT_NEAR(dist.energy(), serial.energy(), 1e-9 * serial.energy());
    if (g.writer()) std::printf("strength %g: %ld bonds broken, %ld contacts, %ld ghost fetches\n", strength,
                                a.bonds_broken, a.contacts, dist.ghost_refreshes());
  }
}

namespace {
/// The particles of `whole` within `halo` of one of [begin, end) (brute force), as global nodes.
std::vector<int> brute_ghosts(const Sample& whole, int begin, int end, double halo) {
  std::vector<int> out;
  for (int b = 0; b < int(whole.p.size()); ++b) {
    if (b >= begin && b < end) continue;
    for (int a = begin; a < end; ++a)
      if ((whole.p.x[std::size_t(a)] - whole.p.x[std::size_t(b)]).norm() <= halo) {
        out.push_back(b);
        break;
      }
  }
  return out;
}

/// Checks a share against the whole it was made from: its own particles, every neighbour within
/// halo as a ghost (and the other ends of its contacts), and the contacts with an owned end.
void expect_share_of(const Sample& whole, const ContactNetwork& wnet, const Sample& s, const ContactNetwork& net,
                     const ProcessGroup& g, double halo) {
  const Share& sh = s.share;
  ASSERT_TRUE(sh.active);
  const NodeRange own = g.owned_particles(int(whole.p.size()));
  ASSERT_EQ(sh.owned_begin, own.begin);
  ASSERT_EQ(sh.n_owned, own.size());
  EXPECT_EQ(g.sum(long(sh.n_owned)), long(whole.p.size()));
  const int n = int(s.p.size());
  for (int a = 0; a < n; ++a) {
    const std::size_t G = std::size_t(sh.global_node(a, n));
    EXPECT_EQ(s.p.id[std::size_t(a)], whole.p.id[G]);
    EXPECT_EQ(s.p.x[std::size_t(a)], whole.p.x[G]) << "a ghost is the owner's copy, bit for bit";
    EXPECT_EQ(s.p.radius[std::size_t(a)], whole.p.radius[G]);
  }
  std::vector<int> want = brute_ghosts(whole, own.begin, own.end, halo);
  std::vector<int> have = sh.ghost_node;
  // A contact's other end is a ghost too (within halo anyway for bonded spheres).
  for (std::size_t c = 0; c < wnet.size(); ++c)
    if (wnet.kind[c] == ContactKind::Pair && own.contains(wnet.i[c]) != own.contains(wnet.j[c]))
      want.push_back(own.contains(wnet.i[c]) ? wnet.j[c] : wnet.i[c]);
  std::sort(want.begin(), want.end());
  want.erase(std::unique(want.begin(), want.end()), want.end());
  EXPECT_TRUE(std::is_sorted(have.begin(), have.end()));
  EXPECT_EQ(have, want);
  long expected = 0;
  for (std::size_t c = 0; c < wnet.size(); ++c) {
    const int j = wnet.kind[c] == ContactKind::Pair ? wnet.j[c] : -1;
    if (own.contains(wnet.i[c]) || (j >= 0 && own.contains(j))) ++expected;
  }
  ASSERT_EQ(long(net.size()), expected);
  for (std::size_t c = 0; c < net.size(); ++c) {
    const int gi = sh.global_node(net.i[c], n);
    const int gj = net.kind[c] == ContactKind::Pair ? sh.global_node(net.j[c], n) : -1;
    bool found = false;
    for (std::size_t w = 0; w < wnet.size() && !found; ++w)
      found = wnet.kind[w] == net.kind[c] && wnet.a2[w] == net.a2[c] &&
              (net.kind[c] != ContactKind::Pair ? wnet.i[w] == gi
                                                : std::minmax(wnet.i[w], wnet.j[w]) == std::minmax(gi, gj));
    EXPECT_TRUE(found) << "local contact " << c << " (" << gi << ", " << gj << ") is not in the whole network";
  }
  EXPECT_EQ(whole_contacts(s, net, g), long(wnet.size()));
}
}  // namespace

// Each rank's share holds its own particles, every particle within the halo of them as a ghost
// (an exact copy), and the contacts that touch its particles; after the particles move (some of
// them across the boundary between two ranks' regions), refreshing the ghosts from the owners gives
// the share of the moved sample.
TEST(Distributed, ShareHoldsOwnParticlesGhostsAndTheirContacts) {
  const ProcessGroup g = world();
  Start st(400, 3.0e-6);
  const double halo = 3.0 * st.s.max_radius();
  Sample s;
  ContactNetwork net;
  make_share(st.s, st.net, g, halo, s, net);
  expect_share_of(st.s, st.net, s, net, g, halo);
  EXPECT_GT(g.sum(long(s.share.ghost_node.size())), 0L);
  // A shear that carries particles far past one another, applied to the whole and to the share alike.
  const double lz = st.s.box.top_z;
  auto moved = [&](const Vec3& x) { return Vec3(x.x() + 2.0e-6 * x.z() / lz, x.y(), x.z() * 0.9); };
  for (Vec3& x : st.s.p.x) x = moved(x);
  for (Vec3& x : s.p.x) x = moved(x);
  refresh_ghosts(s, net, g, halo);
  expect_share_of(st.s, st.net, s, net, g, halo);
}

// The null space of a distributed sample (clusters across ranks, isolated particles, floating
// clusters) is the serial one: the same pinned unknowns at every local node, the same cluster
// sizes and flags, and the same velocities after removing the null modes.
TEST(Distributed, NullSpaceOfAShareIsTheSerialOne) {
  const ProcessGroup g = world();
  Start st(400, 3.0e-6);
  // Drop about half the bonds (deterministically): small clusters, floating ones, isolated particles.
  std::vector<bool> drop(st.net.size());
  for (std::size_t c = 0; c < st.net.size(); ++c) drop[c] = (st.net.i[c] * 7 + (st.net.j[c] + 2) * 13) % 9 < 5;
  st.net.remove(drop);
  const NullSpaceInfo ref = analyze_null_space(int(st.s.p.size()), st.net, true, false);
  ASSERT_GT(ref.isolated_particles, 0);
  ASSERT_GT(ref.floating_clusters, 0);
  Sample s;
  ContactNetwork net;
  make_share(st.s, st.net, g, 3.0 * st.s.max_radius(), s, net);
  const NullSpaceInfo got = analyze_null_space(s, net, true, false, g);
  EXPECT_EQ(got.isolated_particles, ref.isolated_particles);
  EXPECT_EQ(got.floating_clusters, ref.floating_clusters);
  EXPECT_EQ(got.plate_free, ref.plate_free);
  const int n = int(s.p.size()), N = int(st.s.p.size());
  auto pinned = [](const NullSpaceInfo& i, int d) { return std::binary_search(i.pinned_dofs.begin(), i.pinned_dofs.end(), d); };
  for (int a = 0; a <= n; ++a) {
    const int G = s.share.global_node(a, n);
    for (int d = 0; d < 3; ++d) EXPECT_EQ(pinned(got, 3 * G + d), pinned(ref, 3 * G + d)) << "node " << G << " dof " << d;
    if (a == n) break;
    const int kx = got.xy_cluster[std::size_t(a)], rx = ref.xy_cluster[std::size_t(G)];
    ASSERT_EQ(kx < 0, rx < 0) << "node " << G;
    if (kx >= 0) {
      EXPECT_EQ(got.xy_size[std::size_t(kx)], ref.xy_size[std::size_t(rx)]);
      EXPECT_EQ(got.xy_label[std::size_t(kx)], ref.xy_label[std::size_t(rx)]);
    }
    const int kz = got.z_cluster[std::size_t(a)], rz = ref.z_cluster[std::size_t(G)];
    ASSERT_EQ(kz < 0, rz < 0);
    if (kz >= 0) {
      EXPECT_EQ(got.z_size[std::size_t(kz)], ref.z_size[std::size_t(rz)]);
      EXPECT_EQ(got.z_grounded[std::size_t(kz)], ref.z_grounded[std::size_t(rz)]);
    }
  }
  // Velocities: any field, the same on every rank; the share's local entries against the serial.
  Eigen::VectorXd V(3 * (N + 1)), v(3 * (n + 1));
  for (int k = 0; k < V.size(); ++k) V[k] = std::sin(0.37 * k + 1.0);
  for (int a = 0; a <= n; ++a) v.segment<3>(3 * a) = V.segment<3>(3 * s.share.global_node(a, n));
  remove_null_modes(ref, N, V);
  remove_null_modes(got, s, v, g);
  double err = 0.0;
  for (int a = 0; a <= n; ++a)
    err = std::max(err, (v.segment<3>(3 * a) - V.segment<3>(3 * s.share.global_node(a, n))).cwiseAbs().maxCoeff());
  EXPECT_LT(err, 1e-13);
}

// Sintering steps of a distributed sample (each rank holding its share: own particles, ghosts,
// their contacts) follow serial steps of the whole (CHOLMOD) to the solver tolerance; every ghost
// stays the exact copy of its owner's particle, and the contacts are the serial ones.
TEST(Distributed, StepsOfSharesFollowTheSerialSteps) {
  const ProcessGroup g = world();
  Start a(400, 3.0e-6), b(400, 3.0e-6);
  StepControl ctl;
  QuasiStaticSinterer serial{a.law, ctl, make_linear_solver(SolverOptions{})};
  QuasiStaticSinterer dist{b.law, ctl, make_linear_solver(tight_petsc(), g), g};
  Sample s;
  ContactNetwork net;
  make_share(b.s, b.net, g, dist.ghost_halo(b.s), s, net);
  for (int k = 0; k < 6; ++k) {
    const StepRecord ra = serial.step(a.s, a.net, 0.0);
    const StepRecord rb = dist.step(s, net, 0.0);
    EXPECT_EQ(rb.new_contacts, ra.new_contacts) << "step " << k;
    EXPECT_EQ(rb.isolated, ra.isolated);
  }
  EXPECT_EQ(whole_contacts(s, net, g), long(a.net.size()));
  EXPECT_EQ(whole_pair_contacts(s, net, g), long(std::count(a.net.kind.begin(), a.net.kind.end(), ContactKind::Pair)));
  EXPECT_NEAR(s.time, a.s.time, 1e-6 * a.s.time);
  EXPECT_EQ(spread_over_ranks(g, Eigen::VectorXd::Constant(1, s.time)), 0.0);
  EXPECT_NEAR(s.box.top_z, a.s.box.top_z, 1e-9 * a.s.box.top_z);
  const int n = int(s.p.size());
  double dx = 0.0;
  for (int k = 0; k < s.share.n_owned; ++k)
    dx = std::max(dx, (s.p.x[std::size_t(k)] - a.s.p.x[std::size_t(s.share.global_node(k, n))]).norm());
  EXPECT_LT(g.max(dx), 1e-6 * a.s.mean_radius());
  // Every owner's positions, in global order; each ghost must be its owner's copy, bit for bit.
  std::vector<double> mine;
  for (int k = 0; k < s.share.n_owned; ++k)
    for (int d = 0; d < 3; ++d) mine.push_back(s.p.x[std::size_t(k)][d]);
  const std::vector<double> all = g.all_of(mine);
  ASSERT_EQ(all.size(), 3 * a.s.p.size());
  long differ = 0;
  for (int k = s.share.n_owned; k < n; ++k)
    for (int d = 0; d < 3; ++d) differ += s.p.x[std::size_t(k)][d] != all[std::size_t(3 * s.share.global_node(k, n) + d)];
  EXPECT_EQ(g.sum(differ), 0L);
}

// A share with no particle of its own (3 processes, 2 particles) takes part in the steps of a
// distributed state, and the two particles move as in a serial step.
TEST(Distributed, AShareWithNoParticleTakesPartInTheSteps) {
  const ProcessGroup g = world();
  Sample whole;
  whole.box.lx = whole.box.ly = 2e-6;
  whole.box.top_z = 3e-6;
  whole.box.periodic_xy = false;
  whole.box.top = TopMode::Free;
  whole.p.add(0, Vec3(1.0e-6, 1.0e-6, 0.24e-6), 0.25e-6, 0, 0, 0);
  whole.p.add(1, Vec3(1.1e-6, 1.0e-6, 0.70e-6), 0.25e-6, 0, 0, 0);
  ContactNetwork wnet;
  wnet.add(ContactKind::Bottom, 0, -1, 1e-16, 0.01e-6);
  wnet.add(ContactKind::Pair, 0, 1, 1e-16, 0.02e-6);
  wnet.add(ContactKind::Bottom, 1, -1, 1e-16, 0.0);
  SinteringLaw law{SinteringParams{}};
  StepControl ctl;
  ctl.fixed_dt = 1e-3;
  Sample ref = whole;
  ContactNetwork rnet = wnet;
  QuasiStaticSinterer serial{law, ctl, make_linear_solver(SolverOptions{})};
  QuasiStaticSinterer dist{law, ctl, make_linear_solver(tight_petsc(), g), g};
  Sample s;
  ContactNetwork net;
  make_share(whole, wnet, g, dist.ghost_halo(whole), s, net);
  if (g.size() >= 3) EXPECT_EQ(g.sum(long(s.share.n_owned == 0 ? 1 : 0)), long(g.size() - 2));
  for (int k = 0; k < 3; ++k) {
    serial.step(ref, rnet, 0.0);
    dist.step(s, net, 0.0);
  }
  double dx = 0.0;
  for (int a = 0; a < s.share.n_owned; ++a)
    dx = std::max(dx, (s.p.x[std::size_t(a)] - ref.p.x[std::size_t(s.share.owned_begin + a)]).norm());
  EXPECT_LT(g.max(dx), 1e-9 * ref.mean_radius());
  EXPECT_GT((ref.p.x[1] - whole.p.x[1]).norm(), 1e-6 * ref.mean_radius()) << "the particles should have moved";
  EXPECT_EQ(whole_contacts(s, net, g), long(rnet.size()));
}

// The domain of a row of N particles along x (id k at x = k d, global node k), on one process,
// for the whole sample on the group, and for each rank's share: the owned ranges cover the ids
// once, the reductions give the sums known in closed form, each neighbour pair counts on one rank.
TEST(Distributed, DomainReducesLikeTheWholeSample) {
  const ProcessGroup g = world();
  const int N = 25;
  const double d = 1e-6;
  Sample whole;
  whole.box = Box{30e-6, 2e-6, 2e-6, false, TopMode::Free, false};
  for (int k = 0; k < N; ++k) whole.p.add(k, Vec3((k + 0.5) * d, 1e-6, 1e-6), 0.5 * d, 0, 0, 0);
  auto id_sum = [](const Sample& s, const Domain& dom) {
    double v = 0.0;
    for (int a = dom.owned().begin; a < dom.owned().end; ++a) v += double(s.p.id[std::size_t(a)]);
    return dom.sum(v);
  };
  auto pairs_counted = [](const Sample& s, const Domain& dom) {  // neighbours (k, k + 1) held here
    long n = 0;
    for (int a = 0; a < dom.n_local(); ++a)
      for (int b = 0; b < dom.n_local(); ++b)
        if (s.p.id[std::size_t(b)] == s.p.id[std::size_t(a)] + 1) n += dom.counts(a, b);
    return dom.sum(n);
  };
  // Serial form, and the whole sample on the group: every particle owned, no ghosts, identity sums.
  for (const Domain& dom : {Domain(whole, ProcessGroup()), Domain(whole, g), Domain(N)}) {
    EXPECT_EQ(dom.owned().begin, 0);
    EXPECT_EQ(dom.n_owned(), N);
    EXPECT_EQ(dom.ghosts().size(), 0);
    EXPECT_EQ(dom.n_global(), N);
    EXPECT_FALSE(dom.distributed());
    EXPECT_EQ(dom.sum(2.5), 2.5);
    EXPECT_EQ(dom.sum(7L), 7L);
    EXPECT_EQ(dom.max(-3.0), -3.0);
    EXPECT_EQ(dom.global_node(N), N);
    EXPECT_EQ(dom.local_of(7), 7);
    EXPECT_EQ(dom.gather(std::vector<std::int64_t>{4, 2}), (std::vector<std::int64_t>{4, 2}));
  }
  EXPECT_EQ(id_sum(whole, Domain(whole, g)), N * (N - 1) / 2);
  EXPECT_EQ(pairs_counted(whole, Domain(whole, g)), N - 1);
  // The whole sample split over the group: each rank its slice, the sums over the ranks.
  const Domain split = Domain::split(whole, g);
  EXPECT_EQ(split.sum(long(split.n_owned())), N);
  EXPECT_EQ(id_sum(whole, split), N * (N - 1) / 2);
  EXPECT_EQ(pairs_counted(whole, split), N - 1);
  // Each rank's share.
  Sample sh;
  ContactNetwork net;
  make_share(whole, ContactNetwork{}, g, 1.5 * d, sh, net);
  const Domain dom(sh, g);
  EXPECT_EQ(dom.distributed(), g.size() > 1);
  EXPECT_EQ(dom.n_global(), N);
  EXPECT_EQ(dom.n_local(), int(sh.p.size()));
  EXPECT_EQ(dom.ghosts().begin, dom.n_owned());
  EXPECT_EQ(dom.ghosts().end, dom.n_local());
  EXPECT_EQ(dom.sum(long(dom.n_owned())), N);
  EXPECT_EQ(id_sum(sh, dom), N * (N - 1) / 2);
  EXPECT_EQ(pairs_counted(sh, dom), N - 1);
  double lo = N, hi = -1;
  std::vector<std::int64_t> mine;
  for (int a = dom.owned().begin; a < dom.owned().end; ++a) {
    const double id = double(sh.p.id[std::size_t(a)]);
    lo = std::min(lo, id);
    hi = std::max(hi, id);
    mine.push_back(sh.p.id[std::size_t(a)]);
  }
  EXPECT_EQ(dom.min(lo), 0.0);
  EXPECT_EQ(dom.max(hi), N - 1.0);
  std::vector<std::int64_t> all = dom.gather(mine), want(N);
  for (int k = 0; k < N; ++k) want[std::size_t(k)] = k;
  EXPECT_EQ(all, want);  // ranks own consecutive ranges in rank order
  for (int a = 0; a <= dom.n_local(); ++a) {
    const int gnode = dom.global_node(a);
    EXPECT_EQ(dom.local_of(gnode), a);
    if (a < dom.n_local()) EXPECT_EQ(gnode, int(sh.p.id[std::size_t(a)]));  // global node = whole index = id
  }
  if (g.size() > 1) EXPECT_GT(dom.ghosts().size(), 0);  // a row split over ranks has neighbours across
}

// A distributed run gives each process one BLAS thread whatever blas_threads says (a second one
// would share the rank's core and spin there after every call); a serial solver keeps the setting.
TEST(Distributed, EachProcessUsesOneBlasThread) {
  using GetThreads = int (*)();
  auto get = reinterpret_cast<GetThreads>(dlsym(RTLD_DEFAULT, "openblas_get_num_threads"));
  if (!get) GTEST_SKIP() << "the BLAS loaded is not OpenBLAS";
  SolverOptions so;
  so.backend = "petsc";
  so.blas_threads = 2;
  auto serial = make_linear_solver(so, ProcessGroup());
  const int serial_threads = get();
  auto dist = make_linear_solver(so, world());
  EXPECT_EQ(get(), 1);
  if (serial_threads == 1) GTEST_SKIP() << "this OpenBLAS runs one thread whatever it is asked";
  EXPECT_EQ(serial_threads, 2);
}

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  PetscInitialize(&argc, &argv, nullptr, nullptr);
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  if (rank != 0) ::testing::GTEST_FLAG(output) = "";
  const int rc = RUN_ALL_TESTS();
  PetscFinalize();
  return rc;
}
