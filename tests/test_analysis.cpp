// Microstructure analysis against closed forms, Monte Carlo estimates and constructed lattices.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "analysis/microstructure.hpp"
#include "analysis/section.hpp"
#include "analysis/voxel_image.hpp"
#include "app/analyze.hpp"
#include "core/random.hpp"
#include "io/analysis_record.hpp"
#include "io/snapshot.hpp"

#include "test_support.hpp"

using namespace sinter;
namespace fs = std::filesystem;

namespace {

double sphere_v(double r) { return 4.0 / 3.0 * M_PI * r * r * r; }
double cap_v(double r, double h) { return M_PI * h * h * (3.0 * r - h) / 3.0; }  // cap of height h
/// Volume of the lens of spheres r1, r2 at distance d (closed form).
double lens_v(double r1, double r2, double d) {
  if (d >= r1 + r2) return 0.0;
  const double x1 = (d * d + r1 * r1 - r2 * r2) / (2 * d);
  return cap_v(r1, r1 - x1) + cap_v(r2, r2 - (d - x1));
}

/// Sample with free lateral surfaces, a top plate at top_z, and no bonds.
Sample free_sample(double top_z) {
  Sample s;
  s.box.periodic_xy = false;
  s.box.top = TopMode::Plate;
  s.box.top_z = top_z;
  s.box.lx = s.box.ly = 1.0;
  return s;
}

AnalysisSettings fine(double vpd) {
  AnalysisSettings a;
  a.lateral_margin = 0.0;
  a.voxels_per_diameter = vpd;
  return a;
}

}  // namespace

// Two overlapping unequal spheres without a bond network: the analysis uses their lens (geometric
// contact). Porosity, E9 and TPB in closed form.
TEST(Analysis, TwoOverlappingSpheresClosedForm) {
  const double r1 = 0.5e-6, r2 = 0.35e-6, d = 0.7e-6, gap = 0.1e-6;
  Sample s = free_sample(2 * r1 + 2 * gap);
  s.p.add(0, Vec3(r1, r1, r1 + gap), r1, 0, 0, 0);
  s.p.add(1, Vec3(r1 + d, r1, r1 + gap), r2, 1, 1, 0);
  const MicrostructureReport rep = analyze_microstructure(s, ContactNetwork{}, test::materials_with_pore_former(), fine(60));
  // Region: bounding box of the surfaces in x, y; z from 0 to the plate.
  const double vol = (r1 + d + r2) * (2 * r1) * s.box.top_z;
  const double solid = sphere_v(r1) + sphere_v(r2) - lens_v(r1, r2, d);
  const double eps = 1.0 - solid / vol;
  EXPECT_NEAR(rep.region.volume(), vol, 1e-12 * vol);
  EXPECT_NEAR(rep.porosity, eps, 3e-4);
  EXPECT_LT(rep.porosity_error, 3e-4);
  const double x1 = (d * d + r1 * r1 - r2 * r2) / (2 * d);
  const double a = std::sqrt(r1 * r1 - x1 * x1);
  const double area = 4 * M_PI * (r1 * r1 + r2 * r2) - 2 * M_PI * r1 * (r1 - x1) - 2 * M_PI * r2 * (r2 - (d - x1));
  const double sum_v = sphere_v(r1) + sphere_v(r2);
  EXPECT_NEAR(rep.pore_surface, (1 - rep.porosity) * area / sum_v, 1e-9 * rep.pore_surface);
  EXPECT_NEAR(rep.tpb_total, (1 - rep.porosity) * 2 * M_PI * a / sum_v, 1e-9 * rep.tpb_total);
  EXPECT_NEAR(rep.mean_bond_radius, a, 1e-15);
  EXPECT_NEAR(rep.mean_a_over_r, a / r2, 1e-12);
  EXPECT_EQ(rep.pair_contacts, 1);
  EXPECT_DOUBLE_EQ(rep.mean_coordination, 1.0);
  ASSERT_EQ(rep.pairs.size(), 1u);
  EXPECT_TRUE(rep.pairs[0].electronic_ionic);
  EXPECT_NEAR(rep.pairs[0].tpb_density, rep.tpb_total, 1e-9 * rep.tpb_total);
  // E10 with the Sauter diameter: the surface of the same spheres without contacts.
  const double d32 = 2 * (r1 * r1 * r1 + r2 * r2 * r2) / (r1 * r1 + r2 * r2);
  EXPECT_NEAR(rep.pore_surface_bound, 6 * (1 - rep.porosity) / d32, 1e-9 * rep.pore_surface_bound);
  // Neither sphere touches a plane: no spanning cluster, so no active TPB.
  EXPECT_EQ(rep.tpb_active, 0.0);
}

// A sintered bond wider than the lens: E9 removes the caps cut at the bond radius and adds the neck cylinder.
TEST(Analysis, SinteredBondAddsNeckCylinder) {
  const double r = 0.5e-6, d = 1.9 * r, a = 0.8 * r;
  Sample s = free_sample(3 * r);
  s.p.add(0, Vec3(r, r, 1.5 * r), r, 0, 0, 0);
  s.p.add(1, Vec3(r + d, r, 1.5 * r), r, 0, 0, 0);
  ContactNetwork net;
  net.add(ContactKind::Pair, 0, 1, a * a, 2 * r - d);
  const MicrostructureReport rep = analyze_microstructure(s, net, test::materials_with_pore_former(), fine(40));
  const double c = 0.6 * r;                    // sqrt(r^2 - a^2)
  const double area = 2 * 4 * M_PI * r * r - 2 * 2 * M_PI * r * (r - c) + 2 * M_PI * a * (d - 2 * c);
  EXPECT_NEAR(rep.pore_surface, (1 - rep.porosity) * area / (2 * sphere_v(r)), 1e-9 * rep.pore_surface);
  EXPECT_NEAR(neck_length(r, r, d, a), 0.7 * r, 1e-18);
  EXPECT_EQ(rep.tpb_total, 0.0);  // same material
  EXPECT_NEAR(rep.mean_a_over_r, 0.8, 1e-12);
}

namespace {

/// Simple cubic lattice n×n×n, spacing p, periodic in x and y, planes at z = 0 and z = n p, every
/// neighbour pair and every sphere next to a plane bonded with radius a. Material 0 (electronic) in
/// columns with even x index, 1 (ionic) in odd ones.
struct Lattice {
  int n = 4;
  double r = 0.5e-6, p = 0.95e-6, a = 0.3e-6;
  Sample s;
  ContactNetwork net;
  int index(int i, int j, int k) const { return (k * n + j) * n + i; }
  Lattice() {
    s.box.periodic_xy = true;
    s.box.lx = s.box.ly = n * p;
    s.box.top_z = n * p;
    for (int k = 0; k < n; ++k)
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i)
          s.p.add(index(i, j, k), Vec3((i + 0.5) * p, (j + 0.5) * p, (k + 0.5) * p), r, i % 2, i % 2, 0);
    for (int k = 0; k < n; ++k)
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
          const int c = index(i, j, k);
          net.add(ContactKind::Pair, c, index((i + 1) % n, j, k), a * a, 2 * r - p);
          net.add(ContactKind::Pair, c, index(i, (j + 1) % n, k), a * a, 2 * r - p);
          if (k + 1 < n) net.add(ContactKind::Pair, c, index(i, j, k + 1), a * a, 2 * r - p);
          if (k == 0) net.add(ContactKind::Bottom, c, -1, a * a, r - 0.5 * p);
          if (k == n - 1) net.add(ContactKind::Top, c, -1, a * a, r - 0.5 * p);
        }
  }
};

}  // namespace

// Simple cubic lattice of sintered spheres with a known bond radius: every metric in closed form.
TEST(Analysis, SimpleCubicLatticeClosedForm) {
  Lattice L;
  const int n = L.n, N = n * n * n;
  const double r = L.r, p = L.p, a = L.a;
  AnalysisSettings set = fine(40);
  const MicrostructureReport rep = analyze_microstructure(L.s, L.net, test::materials_with_pore_former(), set);
  // The box holds N unit cells, each with the sphere minus 6 caps beyond its faces.
  const double eps = 1.0 - (sphere_v(r) - 6 * cap_v(r, r - 0.5 * p)) / (p * p * p);
  EXPECT_NEAR(rep.porosity, eps, 2e-4);
  for (const auto& slab : rep.profile) EXPECT_NEAR(slab.porosity, eps, 1e-3);
  // Slabs default to one diameter; the height n p = 3.8 diameters tiles as 4 slabs.
  EXPECT_EQ(rep.profile.size(), 4u);
  EXPECT_EQ(rep.particles_in_region, N);
  // Contacts: 3 N − n² pair bonds, 2 n² plane bonds; coordination (6 N − 2 n²)/N.
  const long pairs = 3L * N - n * n;
  EXPECT_EQ(rep.pair_contacts, pairs);
  EXPECT_EQ(rep.plane_contacts, 2L * n * n);
  EXPECT_DOUBLE_EQ(rep.mean_coordination, double(6 * N - 2 * n * n) / N);
  ASSERT_EQ(rep.coordination_histogram.size(), 7u);
  EXPECT_EQ(rep.coordination_histogram[5], 2 * n * n);
  EXPECT_EQ(rep.coordination_histogram[6], N - 2 * n * n);
  EXPECT_NEAR(rep.mean_bond_radius, a, 1e-15);
  EXPECT_NEAR(rep.std_bond_radius, 0.0, 1e-15);
  EXPECT_NEAR(rep.mean_a_over_r, a / r, 1e-12);
  // E9: 6 caps per sphere, pair necks of length p − 2c, plane necks of length p/2 − c.
  const double c = std::sqrt(r * r - a * a);
  const double area = N * (4 * M_PI * r * r - 6 * 2 * M_PI * r * (r - c)) + pairs * 2 * M_PI * a * (p - 2 * c) +
                      2.0 * n * n * 2 * M_PI * a * (0.5 * p - c);
  const double norm = (1 - rep.porosity) / (N * sphere_v(r));
  EXPECT_NEAR(rep.pore_surface, norm * area, 1e-9 * rep.pore_surface);
  // TPB: only the x bonds join the two materials (n³ of them), all in spanning clusters.
  EXPECT_NEAR(rep.tpb_total, norm * N * 2 * M_PI * a, 1e-9 * rep.tpb_total);
  EXPECT_NEAR(rep.tpb_active, rep.tpb_total, 1e-9 * rep.tpb_total);
  EXPECT_NEAR(rep.electronic_fraction, 0.5, 1e-12);
  ASSERT_EQ(rep.percolation.size(), 2u);
  for (const auto& pp : rep.percolation) {
    EXPECT_EQ(pp.clusters, n / 2);  // one cluster per column plane x = const
    EXPECT_NEAR(pp.spanning_fraction, 1.0, 1e-12);
    EXPECT_NEAR(pp.largest_fraction, 2.0 / n, 1e-12);
  }
  ASSERT_EQ(rep.pairs.size(), 3u);  // NiO–NiO, NiO–YSZ, YSZ–YSZ
  EXPECT_EQ(rep.pairs[0].contacts, long(n / 2 * (n * n + (n - 1) * n)));  // y and z bonds inside the x planes
  EXPECT_EQ(rep.pairs[1].contacts, long(N));
}

// Cutting one electronic plane off the top (its top row made ionic) leaves its TPB inactive:
// hand count 60 electronic–ionic bonds, 32 of them active.
TEST(Analysis, ActiveTpbNeedsPercolatingClusters) {
  Lattice L;
  const int n = L.n;
  for (int j = 0; j < n; ++j) L.s.p.material[std::size_t(L.index(2, j, n - 1))] = 1;
  const MicrostructureReport rep = analyze_microstructure(L.s, L.net, test::materials_with_pore_former(), fine(20));
  const double norm = (1 - rep.porosity) / (n * n * n * sphere_v(L.r));
  EXPECT_NEAR(rep.tpb_total, norm * 60 * 2 * M_PI * L.a, 1e-9 * rep.tpb_total);
  EXPECT_NEAR(rep.tpb_active, norm * 32 * 2 * M_PI * L.a, 1e-9 * rep.tpb_active);
  const PhasePercolation& e = rep.percolation[0];
  EXPECT_EQ(e.phase, Phase::Electronic);
  EXPECT_EQ(e.clusters, 2);
  EXPECT_NEAR(e.spanning_fraction, 16.0 / 28.0, 1e-12);
  EXPECT_NEAR(e.bottom_fraction, 1.0, 1e-12);
  const PhasePercolation& i = rep.percolation[1];
  EXPECT_EQ(i.clusters, 1);
  EXPECT_NEAR(i.spanning_fraction, 1.0, 1e-12);
}

// Percolation on constructed columns: touching chain bottom-to-top spans; a chain with a gap does not.
TEST(Analysis, PercolationOfChains) {
  const double r = 0.5e-6, p = 0.98e-6;
  const int m = 8;
  for (int gap_at : {-1, 4}) {
    Sample s = free_sample(m * p);
    double z = 0.5 * p;
    for (int k = 0; k < m; ++k) {
      if (k == gap_at) z += 0.2 * p;  // breaks the chain: no overlap across the gap
      s.p.add(k, Vec3(r, r, z), r, 0, 0, 0);
      z += p;
    }
    if (gap_at >= 0) s.box.top_z = z - 0.5 * p;  // the plate still touches the last sphere
    const MicrostructureReport rep = analyze_microstructure(s, ContactNetwork{}, test::materials_with_pore_former(), fine(10));
    ASSERT_EQ(rep.percolation.size(), 1u);
    const PhasePercolation& pp = rep.percolation[0];
    if (gap_at < 0) {
      EXPECT_EQ(pp.clusters, 1);
      EXPECT_EQ(pp.spanning_clusters, 1);
      EXPECT_NEAR(pp.spanning_fraction, 1.0, 1e-12);
    } else {
      EXPECT_EQ(pp.clusters, 2);
      EXPECT_EQ(pp.spanning_clusters, 0);
      EXPECT_EQ(pp.spanning_fraction, 0.0);
      EXPECT_NEAR(pp.bottom_fraction, 0.5, 1e-12);
      EXPECT_NEAR(pp.top_fraction, 0.5, 1e-12);
    }
  }
}

namespace {

/// Random spheres in a box, overlapping in pairs but never three at a point (rejection sampling
/// rejects any sphere that would overlap two mutually overlapping spheres).
Sample random_pairwise(int n, std::uint64_t seed, double* box) {
  Rng rng(seed);
  const double L = 3.0e-6;
  *box = L;
  Sample s = free_sample(L);
  int tries = 0;
  while (int(s.p.size()) < n && tries++ < 200000) {
    const double r = 0.3e-6 + 0.2e-6 * rng.uniform();
    const Vec3 c(r + (L - 2 * r) * rng.uniform(), r + (L - 2 * r) * rng.uniform(), r + (L - 2 * r) * rng.uniform());
    std::vector<int> hit;
    bool ok = true;
    for (std::size_t k = 0; k < s.p.size() && ok; ++k) {
      const double d = (s.p.x[k] - c).norm();
      if (d < s.p.radius[k] + r) {
        if (d < 1.2 * std::max(r, s.p.radius[k])) ok = false;  // no deep overlaps
        hit.push_back(int(k));
      }
    }
    if (!ok || hit.size() > 1) continue;
    if (hit.size() == 1) {  // the partner must not already overlap another sphere
      const std::size_t q = std::size_t(hit[0]);
      for (std::size_t k = 0; k < s.p.size(); ++k)
        if (k != q && (s.p.x[k] - s.p.x[q]).norm() < s.p.radius[k] + s.p.radius[q]) ok = false;
    }
    if (ok) s.p.add(long(s.p.size()), c, r, int(s.p.size() % 2), 0, 0);
  }
  return s;
}

}  // namespace

// Union volume and surface of random configurations against Monte Carlo estimates with 4σ bars.
TEST(Analysis, RandomConfigurationsAgainstMonteCarlo) {
  for (std::uint64_t seed : {11u, 12u}) {
    double L = 0;
    Sample s = random_pairwise(40, seed, &L);
    ASSERT_GT(s.p.size(), 30u);
    const std::vector<Bond> bonds = analysis_bonds(s, ContactNetwork{});
    ASSERT_GT(bonds.size(), 3u);  // the test needs overlapping pairs
    AnalysisSettings set = fine(30);
    const MicrostructureReport rep = analyze_microstructure(s, ContactNetwork{}, test::materials_with_pore_former(), set);
    Rng rng(seed + 100);
    // Volume: uniform points in the measuring region.
    const Region& reg = rep.region;
    const int M = 400000;
    long in = 0;
    for (int k = 0; k < M; ++k) {
      const Vec3 q = reg.lo + (reg.hi - reg.lo).cwiseProduct(Vec3(rng.uniform(), rng.uniform(), rng.uniform()));
      for (std::size_t b = 0; b < s.p.size(); ++b)
        if ((q - s.p.x[b]).squaredNorm() < s.p.radius[b] * s.p.radius[b]) {
          ++in;
          break;
        }
    }
    const double f = double(in) / M, sigma = std::sqrt(f * (1 - f) / M);
    EXPECT_NEAR(1.0 - rep.porosity, f, 4 * sigma + 2 * rep.porosity_error) << "seed " << seed;
    // Surface: uniform points on each sphere, kept when outside every other sphere.
    double area = 0, var = 0, sum_v = 0;
    const int P = 20000;
    for (std::size_t b = 0; b < s.p.size(); ++b) {
      long out = 0;
      for (int k = 0; k < P; ++k) {
        const Vec3 u = Vec3(rng.normal(), rng.normal(), rng.normal()).normalized();
        const Vec3 q = s.p.x[b] + s.p.radius[b] * u;
        bool covered = false;
        for (std::size_t o = 0; o < s.p.size() && !covered; ++o)
          covered = o != b && (q - s.p.x[o]).squaredNorm() < s.p.radius[o] * s.p.radius[o];
        out += !covered;
      }
      const double full = 4 * M_PI * s.p.radius[b] * s.p.radius[b], fr = double(out) / P;
      area += full * fr;
      var += full * full * fr * (1 - fr) / P;
      sum_v += sphere_v(s.p.radius[b]);
    }
    const double measured_area = rep.pore_surface * sum_v / (1 - rep.porosity);
    EXPECT_NEAR(measured_area, area, 4 * std::sqrt(var) + 1e-9 * area) << "seed " << seed;
  }
}

namespace {

/// Least-squares slope of log(err) against log(h).
double observed_order(const std::vector<double>& h, const std::vector<double>& err) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double n = double(h.size());
  for (std::size_t k = 0; k < h.size(); ++k) {
    const double x = std::log(h[k]), y = std::log(err[k]);
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

}  // namespace

// The voxel image's porosity and level-set surface converge to the closed forms as the voxel
// shrinks; the observed orders are printed. Counting voxel faces does not converge (printed too).
TEST(Analysis, VoxelImageConverges) {
  const double r1 = 0.5e-6, r2 = 0.4e-6, d = 0.75e-6, gap = 0.2e-6;
  Sample s = free_sample(2 * r1 + 2 * gap);
  const Vec3 c1(r1 + gap, r1 + gap, r1 + gap);
  s.p.add(0, c1, r1, 0, 0, 0);
  // Off-axis direction so the neck is not aligned with the grid.
  s.p.add(1, c1 + d * Vec3(0.8, 0.36, 0.48).normalized(), r2, 1, 0, 0);
  Region reg;
  reg.lo = Vec3::Zero();
  reg.hi = Vec3(2 * r1 + 2 * gap + d, 2 * r1 + 2 * gap + d, 2 * r1 + 2 * gap + d);
  const double x1 = (d * d + r1 * r1 - r2 * r2) / (2 * d);
  const double solid = sphere_v(r1) + sphere_v(r2) - lens_v(r1, r2, d);
  const double area = 4 * M_PI * (r1 * r1 + r2 * r2) - 2 * M_PI * r1 * (r1 - x1) - 2 * M_PI * r2 * (r2 - (d - x1));
  std::vector<double> hs, e_por, e_surf;
  for (double vpd : {8.0, 16.0, 32.0, 64.0}) {
    const VoxelGrid g = voxel_grid(reg, 2 * r1 / vpd);
    const VoxelImageSummary sum = build_voxel_image(s, test::materials_with_pore_former(), g, true, nullptr);
    const double eps = 1.0 - solid / g.volume();
    const double s_exact = area / g.volume();
    hs.push_back(g.voxel);
    e_por.push_back(std::abs(sum.porosity - eps) / (1 - eps));
    e_surf.push_back(std::abs(sum.surface_levelset - s_exact) / s_exact);
    std::printf("voxels/diameter %3.0f: solid error %.2e, level-set surface error %.2e, face-count surface error %+.3f\n",
                vpd, e_por.back(), e_surf.back(), sum.surface_faces / s_exact - 1);
    // Labels: material 1 owns the larger sphere; the split follows the radical plane.
    EXPECT_NEAR(sum.label_fraction[1] + sum.label_fraction[2], 1 - sum.porosity, 1e-12);
  }
  const double p_por = observed_order(hs, e_por), p_surf = observed_order(hs, e_surf);
  std::printf("observed order, two spheres: solid volume %.2f, level-set surface %.2f\n", p_por, p_surf);
  EXPECT_LT(e_por.back(), 1e-3);
  EXPECT_LT(e_surf.back(), 3e-3);
  EXPECT_GT(p_por, 1.5);
  // The neck circle is a kink of the surface: the triangulation cuts the corner over a width ~h,
  // which makes the union's surface first order; a smooth surface (one sphere) is second order.
  EXPECT_GT(p_surf, 1.0);
  Sample one = free_sample(1.0);
  one.p.add(0, Vec3(1.01e-6, 0.98e-6, 1.03e-6), r1, 0, 0, 0);
  Region box;
  box.hi = Vec3(2e-6, 2e-6, 2e-6);
  std::vector<double> e_one;
  for (double h : hs) {
    const VoxelGrid g = voxel_grid(box, h);
    const double exact = 4 * M_PI * r1 * r1 / g.volume();
    e_one.push_back(std::abs(build_voxel_image(one, test::materials_with_pore_former(), g, true, nullptr).surface_levelset / exact - 1));
  }
  const double p_one = observed_order(hs, e_one);
  std::printf("observed order, one sphere: level-set surface %.2f (error %.2e at the finest voxel)\n", p_one,
              e_one.back());
  EXPECT_GT(p_one, 1.8);
}

// The image's porosity agrees with the porosity meter's on a packed-like lattice, and the section
// cuts exactly the spheres the plane crosses, with the right disk radii.
TEST(Analysis, VoxelImageAndSectionOnLattice) {
  Lattice L;
  const MicrostructureReport rep = analyze_microstructure(L.s, L.net, test::materials_with_pore_former(), fine(40));
  const VoxelGrid g = voxel_grid(rep.region, 2 * L.r / 40);
  const VoxelImageSummary sum = build_voxel_image(L.s, test::materials_with_pore_former(), g, false, nullptr);
  // The lattice is commensurate with the grid, so every sphere has the same sampling error and
  // the errors add up instead of averaging out: a looser bound than for random packings.
  EXPECT_NEAR(sum.porosity, rep.porosity, 1.5e-3);
  EXPECT_NEAR(sum.label_fraction[1], sum.label_fraction[2], 2e-3);  // half the solid is each material
  const double z = 1.2 * L.p;  // crosses layer k = 1 only (centre 1.5 p, distance 0.3 p < r)
  const auto disks = section_disks(L.s, test::materials_with_pore_former(), analysis_bonds(L.s, L.net), 2, z);
  ASSERT_EQ(disks.size(), std::size_t(L.n * L.n));
  for (const auto& dk : disks) {
    EXPECT_NEAR(dk.r, std::sqrt(L.r * L.r - 0.09 * L.p * L.p), 1e-15);
    EXPECT_EQ(dk.coordination, 6);
  }
}

// Pore formers count as pore: a fugitive sphere changes neither porosity nor contacts.
TEST(Analysis, PoreFormersArePore) {
  Lattice L;
  const MicrostructureReport a = analyze_microstructure(L.s, L.net, test::materials_with_pore_former(), fine(20));
  Lattice M;
  M.s.p.add(999, Vec3(0.5 * M.p, 0.5 * M.p, 0.5 * M.p), 0.3e-6, 2, 2, 0);  // overlaps a sphere
  const MicrostructureReport b = analyze_microstructure(M.s, M.net, test::materials_with_pore_former(), fine(20));
  EXPECT_EQ(a.porosity, b.porosity);
  EXPECT_EQ(a.pair_contacts, b.pair_contacts);
  EXPECT_EQ(b.particles, a.particles);
}

// Two stacked layers: the interface is the best split of the centres, the layer porosities follow.
TEST(Analysis, LayerInterfaceAndLayerPorosity) {
  Lattice L;  // 4 layers of spheres; label the lower two layer 0, the upper two layer 1
  for (std::size_t k = 0; k < L.s.p.size(); ++k) L.s.p.layer[k] = L.s.p.x[k].z() > 2 * L.p ? 1 : 0;
  const std::vector<double> z = layer_interfaces(L.s, std::vector<bool>(L.s.p.size(), false));
  ASSERT_EQ(z.size(), 1u);
  EXPECT_NEAR(z[0], 2 * L.p, 1e-15);  // midway between the centres at 1.5 p and 2.5 p
  const MicrostructureReport rep = analyze_microstructure(L.s, L.net, test::materials_with_pore_former(), fine(40));
  ASSERT_EQ(rep.layers.size(), 2u);
  EXPECT_NEAR(rep.layers[0].z_hi, 2 * L.p, 1e-15);
  EXPECT_NEAR(rep.layers[0].porosity, rep.porosity, 1e-3);
  EXPECT_NEAR(rep.layers[1].porosity, rep.porosity, 1e-3);
  EXPECT_EQ(rep.layers[1].particles, 32);
  ASSERT_EQ(rep.profile.size(), 4u);
  EXPECT_EQ(rep.profile[1].layer, 0);
  EXPECT_EQ(rep.profile[2].layer, 1);
}

// E8 and E11 against hand-evaluated numbers.
TEST(Analysis, EstimatesE8E11) {
  EXPECT_NEAR(e8_porosity(0.3, 0.41, 0.65), 0.3 + 0.41 * 0.7 * 0.65, 1e-15);
  // ε = 0.35, ε0 = 0.5: ((1 − 0.5)/(1 − 0.35))^(1/3) = 0.916260…, Z = 6, Φ = 0.65, R = 0.25 µm.
  const double ratio = std::cbrt(0.5 / 0.65);
  const double expect = 3 * 0.65 * 6 * 0.65 * 0.35 / (0.25e-6 * 0.25e-6) * std::sqrt(1 - ratio);
  EXPECT_NEAR(e11_coordination_form(0.35, 0.5, 6, 0.65, 0.25e-6), expect, 1e-9 * expect);
  EXPECT_NEAR(ratio, 0.9162603, 1e-6);
  // Simple form equals the Z = 6 form when t/t0 equals the cube root above (isotropic shrinkage).
  EXPECT_NEAR(e11_thickness_form(0.35, ratio, 0.65, 0.5e-6), expect, 1e-9 * expect);
}

// Records: the JSON parses back with the measured values; the run-level CSV has one row per record;
// the figure script draws the PNGs.
TEST(Analysis, RecordsSeriesAndFigures) {
  const fs::path dir = fs::path(SINTER_TEST_TMP) / "analysis_records";
  fs::remove_all(dir);
  fs::create_directories(dir);
  Lattice L;
  const MaterialTable mats = test::materials_with_pore_former();
  SnapshotMeta meta;
  meta.stage = "green";
  meta.label = "lattice";
  write_snapshot((dir / "000_green.h5").string(), L.s, ContactNetwork{}, mats, meta);
  Lattice shrunk;  // the same lattice, 2 % closer and with wider bonds, as a "sintered" stop
  for (auto& x : shrunk.s.p.x) x *= 0.98;
  shrunk.s.box.top_z *= 0.98;
  shrunk.s.box.periodic_xy = false;  // free lateral surfaces: the bonds that wrapped around are dropped
  std::vector<bool> wraps(shrunk.net.size(), false);
  for (std::size_t c = 0; c < shrunk.net.size(); ++c)
    wraps[c] = shrunk.net.j[c] >= 0 &&
               (shrunk.s.p.x[std::size_t(shrunk.net.i[c])] - shrunk.s.p.x[std::size_t(shrunk.net.j[c])]).norm() > 1.5 * L.p;
  shrunk.net.remove(wraps);
  meta.stage = "sintering";
  meta.label = "stop 1";
  meta.tau = 100.0;
  shrunk.s.time = 50.0;
  write_snapshot((dir / "001_stop.h5").string(), shrunk.s, shrunk.net, mats, meta);
  AnalyzeOptions opt;
  opt.settings = fine(20);
  opt.exports.image = true;
  opt.exports.image_voxels_per_diameter = 10;
  opt.exports.level_set = true;
  opt.figures = true;
  for (const char* f : {"000_green.h5", "001_stop.h5"}) analyze_snapshot((dir / f).string(), opt);
  std::ifstream in(dir / "001_stop.analysis.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["format"], "sinter-analysis");
  EXPECT_EQ(j["source"]["green_reference"], "000_green.h5");
  EXPECT_NEAR(j["source"]["normalized_time"].get<double>(), 0.5, 1e-12);
  EXPECT_NEAR(j["sample"]["shrinkage"]["z"].get<double>(), 0.02, 1e-12);
  EXPECT_EQ(j["contacts"]["pair_contacts"].get<long>(), 3 * 3 * 16);  // (n − 1) n² bonds along each axis
  EXPECT_TRUE(j["tpb"]["e11_coordination_per_m2"].is_number());
  EXPECT_TRUE(j["voxel_image"]["surface_levelset_per_m"].is_number());
  EXPECT_NEAR(j["voxel_image"]["porosity"].get<double>(), j["porosity"]["value"].get<double>(), 2e-2);
  EXPECT_EQ(collect_series(dir.string(), (dir / "analysis.csv").string()), 2);
  std::ifstream csv(dir / "analysis.csv");
  std::string header, row0, row1, extra;
  std::getline(csv, header);
  std::getline(csv, row0);
  std::getline(csv, row1);
  EXPECT_FALSE(std::getline(csv, extra));
  EXPECT_NE(header.find("tpb_NiO_YSZ_per_m2"), std::string::npos);
  EXPECT_EQ(row1.rfind("001_stop.h5,sintering,", 0), 0u);
  for (const char* f : {"001_stop.labels.h5", "001_stop.labels.xdmf", "001_stop.labels.raw", "001_stop.labels.mhd",
                        "001_stop.profile.csv", "001_stop.section.csv", "001_stop.pairs.csv",
                        "001_stop.percolation.csv", "001_stop.coordination.csv"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  EXPECT_FALSE(is_snapshot_name("001_stop.labels.h5"));
  EXPECT_TRUE(is_snapshot_name("001_stop.h5"));
  const std::uintmax_t raw = fs::file_size(dir / "001_stop.labels.raw");
  EXPECT_GT(raw, 1000u);
  for (const char* f : {"001_stop.profile.png", "001_stop.section.png", "001_stop.section_coordination.png"}) {
    ASSERT_TRUE(fs::exists(dir / f)) << f << " (python3-matplotlib installed?)";
    EXPECT_GT(fs::file_size(dir / f), 5000u) << f;
  }
}

// The free-top height is the mean of the column tops: exact on a lattice, and one particle on top of
// one of the n² columns raises it by (its height) / n² only.
TEST(Analysis, ColumnTopHeight) {
  Lattice L;
  const double column = L.p;  // one lattice column per cell
  const double top = (L.n - 0.5) * L.p + L.r;
  EXPECT_NEAR(column_top_height(L.s, {}, column), top, 1e-15);
  L.s.p.add(999, Vec3(0.5 * L.p, 0.5 * L.p, top + L.r), L.r, 0, 0, 0);
  EXPECT_NEAR(column_top_height(L.s, {}, column), top + 2 * L.r / (L.n * L.n), 1e-15);
}
