// Green packing: target porosity reached (checked on the voxel union), overlaps bounded (brute
// force over all pairs), composition, and reproducibility by seed.
#include <gtest/gtest.h>

#include "analysis/porosity.hpp"
#include "test_support.hpp"

using namespace sinter;

namespace {
struct Checked {
  Sample s;
  PackingReport rep;
};
const Checked& packing() {
  static const Checked c = [] {
    Checked k;
    k.s = test::packed(800, 3.5e-6, 11, &k.rep);
    return k;
  }();
  return c;
}
}  // namespace

TEST(Packing, ReachesTheTargetPorosity) {
  const Sample& s = packing().s;
  PorosityMeter m;
  const double eps = m.porosity(s, measuring_region(s, 0, 0), 2 * s.mean_radius() / 24.0);
  EXPECT_NEAR(eps, 0.5, 3e-3);  // union of spheres; the small adhesive overlaps make it slightly porous
  EXPECT_NEAR(packing().rep.porosity, 0.5, 1e-12);
}

TEST(Packing, OverlapsAreBoundedAndParticlesInTheBox) {
  const Sample& s = packing().s;
  const std::size_t n = s.p.size();
  double worst = 0.0;
  long touching = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double r = s.p.radius[i];
    EXPECT_GE(s.p.x[i].x(), 0.0);
    EXPECT_LT(s.p.x[i].x(), s.box.lx);
    EXPECT_GE(s.p.x[i].z() - r, -0.03 * r);
    EXPECT_LE(s.p.x[i].z() + r, s.box.top_z + 0.03 * r);
    for (std::size_t j = i + 1; j < n; ++j) {
      Vec3 d = s.p.x[j] - s.p.x[i];
      d.x() -= s.box.lx * std::round(d.x() / s.box.lx);
      d.y() -= s.box.ly * std::round(d.y() / s.box.ly);
      const double rs = r * s.p.radius[j] / (r + s.p.radius[j]);
      const double h = r + s.p.radius[j] - d.norm();
      worst = std::max(worst, h / rs);
      if (h > 0) ++touching;
    }
  }
  // Bonded pairs sit near h_eq = 0.005 R*; adhesion may squeeze a few a little more.
  EXPECT_LT(worst, 0.05);
  EXPECT_NEAR(worst, packing().rep.max_overlap, 1e-12);  // the report tells the truth
  EXPECT_LT(packing().rep.residual, 1e-2);                // relaxed to the default tolerance
  EXPECT_GT(2.0 * double(touching) / double(n), 3.0);  // a connected green network
}

TEST(Packing, CompositionFollowsTheVolumeFractions) {
  const Sample& s = packing().s;
  double v[2] = {0, 0};
  for (std::size_t i = 0; i < s.p.size(); ++i) v[s.p.material[i]] += std::pow(s.p.radius[i], 3);
  EXPECT_NEAR(v[0] / (v[0] + v[1]), 0.65, 0.01);
  for (double r : s.p.radius) {
    EXPECT_GE(r, 0.25e-6 * 0.95 - 1e-18);
    EXPECT_LE(r, 0.25e-6 * 1.05 + 1e-18);
  }
}

TEST(Packing, SameSeedSamePackingOtherSeedOther) {
  const Sample a = test::packed(300, 2.5e-6, 5), b = test::packed(300, 2.5e-6, 5),
               c = test::packed(300, 2.5e-6, 6);
  ASSERT_EQ(a.p.size(), b.p.size());
  bool same = true, differs = false;
  for (std::size_t i = 0; i < a.p.size(); ++i) {
    same = same && a.p.x[i] == b.p.x[i] && a.p.radius[i] == b.p.radius[i];
    differs = differs || a.p.x[i] != c.p.x[i];
  }
  EXPECT_TRUE(same);
  EXPECT_TRUE(differs);
}

TEST(Packing, SpeciesCountsFromTotalOrVolume) {
  const Layer l = test::nio_ysz_layer();
  const auto n = species_counts(l, 1000, 0.0);
  EXPECT_EQ(n[0] + n[1], 1000);
  EXPECT_NEAR(double(n[0]) / 1000.0, 0.65, 0.002);  // equal mean volumes: number = volume fraction
}

namespace {
/// A tiled packing of n particles (tiles of about per_tile particles) with the settings of test::packed.
Sample tiled(long n, double lateral, long per_tile, PackingReport* rep, PackingSettings ps = PackingSettings()) {
  ps.lx = ps.ly = lateral;
  ps.n_particles = n;
  ps.seed = 11;
  ps.placement = Placement::Tiled;
  ps.tile_particles = per_tile;
  return pack_layer(test::nio_ysz_layer(), test::two_materials(), ps, rep);
}
/// Largest overlap h / R* of any pair (brute force, minimum image in x and y).
double largest_overlap(const Sample& s) {
  double worst = -1.0;
  for (std::size_t i = 0; i < s.p.size(); ++i)
    for (std::size_t j = i + 1; j < s.p.size(); ++j) {
      Vec3 d = s.p.x[j] - s.p.x[i];
      d.x() -= s.box.lx * std::round(d.x() / s.box.lx);
      d.y() -= s.box.ly * std::round(d.y() / s.box.ly);
      const double ri = s.p.radius[i], rj = s.p.radius[j];
      worst = std::max(worst, (ri + rj - d.norm()) / (ri * rj / (ri + rj)));
    }
  return worst;
}
}  // namespace

// The tiled placement (tiles of ~60 particles: 2 x 2 x 3 of them here, all 8 colours used) leaves no
// pair overlapping: compacted by 0.05 % without relaxation, the largest overlap is below 1e-3 R*
// for both placements, and its particles are the sequential placement's (same draws, same ids).
TEST(Packing, TiledPlacementLeavesNoOverlap) {
  PackingSettings ps;
  ps.initial_porosity = 0.8;
  ps.porosity = 0.7999;
  ps.compaction_steps = 1;
  ps.relax_iterations = 0;
  ps.final_iterations = 0;
  PackingReport rep;
  const Sample t = tiled(800, 3.5e-6, 60, &rep, ps);
  ps.placement = Placement::Sequential;
  ps.lx = ps.ly = 3.5e-6;
  ps.n_particles = 800;
  ps.seed = 11;
  const Sample q = pack_layer(test::nio_ysz_layer(), test::two_materials(), ps, nullptr);
  ASSERT_EQ(t.p.size(), 800u);
  EXPECT_LT(largest_overlap(t), 1e-3);
  EXPECT_LT(largest_overlap(q), 1e-3);
  EXPECT_LT(rep.max_overlap, 1e-3);
  EXPECT_EQ(t.p.radius, q.p.radius);
  EXPECT_EQ(t.p.material, q.p.material);
  for (std::size_t a = 0; a < t.p.size(); ++a) EXPECT_EQ(t.p.id[a], std::int64_t(a));
  EXPECT_NE(t.p.x, q.p.x);
  // Uniform in z: each third of the height holds a third of the particles (within 4 standard deviations).
  int third[3] = {0, 0, 0};
  for (const Vec3& x : t.p.x) ++third[std::min(2, int(3 * x.z() / t.box.top_z))];
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(third[k], 800.0 / 3, 4 * std::sqrt(800 * 2.0 / 9)) << k;
}

// A tiled packing reaches the same green state as the sequential one, statistically: the target
// porosity (exact, and on the voxel union), bounded overlaps, the bonded pairs per particle and the
// solid fraction of the lower and upper halves within a few per cent of the sequential packing's.
TEST(Packing, TiledPackingIsStatisticallyTheSequentialOne) {
  PackingReport rt;
  const Sample t = tiled(800, 3.5e-6, 60, &rt);
  const Sample& q = packing().s;
  const PackingReport& rq = packing().rep;
  EXPECT_NEAR(rt.porosity, 0.5, 1e-12);
  EXPECT_EQ(t.box.top_z, q.box.top_z);  // the same particles: the same green height
  EXPECT_LT(rt.residual, 1e-2);
  EXPECT_LT(rt.max_overlap, 2 * rq.max_overlap) << rq.max_overlap;
  EXPECT_NEAR(double(rt.bonded_pairs) / double(rq.bonded_pairs), 1.0, 0.05);
  PorosityMeter m;
  const double v = 2 * q.mean_radius() / 16.0;
  EXPECT_NEAR(m.porosity(t, measuring_region(t, 0, 0), v), m.porosity(q, measuring_region(q, 0, 0), v), 5e-3);
  for (int half = 0; half < 2; ++half) {
    auto solid = [&](const Sample& s) {
      Region r = measuring_region(s, 0, 0);
      r.lo.z() = half * 0.5 * s.box.top_z;
      r.hi.z() = (half + 1) * 0.5 * s.box.top_z;
      return 1.0 - m.porosity(s, r, v);
    };
    EXPECT_NEAR(solid(t), solid(q), 0.02) << "half " << half;
  }
}

namespace {
/// Closed form of the truncated lognormal (ln D normal, median d, σ s, cut to [a, b]):
/// E[D^k] = d^k exp(k²s²/2) (Φ(β − ks) − Φ(α − ks)) / (Φ(β) − Φ(α)), α = ln(a/d)/s, β = ln(b/d)/s.
double truncated_moment(double d, double s, double a, double b, int k) {
  auto phi = [](double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); };
  const double al = std::log(a / d) / s, be = std::log(b / d) / s;
  return std::pow(d, k) * std::exp(0.5 * k * k * s * s) * (phi(be - k * s) - phi(al - k * s)) / (phi(be) - phi(al));
}
/// E[D^k] by quadrature of the parent density over ln D in [ln a, ln b] (Simpson, 4000 intervals).
double quadrature_moment(double d, double s, double a, double b, int k) {
  const int n = 4000;
  const double lo = std::log(a), hi = std::log(b), h = (hi - lo) / n;
  double num = 0, den = 0;
  for (int q = 0; q <= n; ++q) {
    const double y = lo + q * h, wq = (q == 0 || q == n) ? 1 : (q % 2 ? 4 : 2);
    const double pdf = std::exp(-0.5 * std::pow((y - std::log(d)) / s, 2));
    num += wq * pdf * std::exp(k * y);
    den += wq * pdf;
  }
  return num / den;
}
}  // namespace

// A lognormal cut to [d_min, d_max]: every draw inside, the draws' moments and mean_volume those of
// the truncated distribution (closed form and quadrature), not the parent's.
TEST(Packing, TruncatedLognormalHasTheTruncatedMoments) {
  Species sp;
  sp.distribution = SizeDistribution::Lognormal;
  sp.diameter = 1e-6;
  sp.spread = 0.6;
  sp.d_min = 0.5e-6;
  sp.d_max = 2.5e-6;
  for (int k : {1, 3}) {
    EXPECT_NEAR(truncated_moment(1e-6, 0.6, 0.5e-6, 2.5e-6, k) / quadrature_moment(1e-6, 0.6, 0.5e-6, 2.5e-6, k), 1.0,
                1e-9);
    EXPECT_NEAR(sp.moment(k) / truncated_moment(1e-6, 0.6, 0.5e-6, 2.5e-6, k), 1.0, 1e-12);
  }
  const double m3 = truncated_moment(1e-6, 0.6, 0.5e-6, 2.5e-6, 3);
  EXPECT_NEAR(sp.mean_volume() / (M_PI / 6 * m3), 1.0, 1e-12);
  EXPECT_LT(m3, 0.8 * std::pow(1e-6, 3) * std::exp(4.5 * 0.36));  // the parent's E[D^3] is far larger
  Rng rng(7);
  const int n = 400000;
  double s1 = 0, s3 = 0, lo = 1, hi = 0;
  for (int q = 0; q < n; ++q) {
    const double x = sp.draw_diameter(rng);
    s1 += x;
    s3 += x * x * x;
    lo = std::min(lo, x);
    hi = std::max(hi, x);
  }
  EXPECT_GE(lo, 0.5e-6);
  EXPECT_LE(hi, 2.5e-6);
  // Standard errors: about 0.07 % for the mean, 0.2 % for E[D^3] with this many draws.
  EXPECT_NEAR(s1 / n / truncated_moment(1e-6, 0.6, 0.5e-6, 2.5e-6, 1), 1.0, 3e-3);
  EXPECT_NEAR(s3 / n / m3, 1.0, 1e-2);
  // The window's share of the parent: Φ(ln 2.5/0.6) − Φ(ln 0.5/0.6).
  const double phi_b = 0.5 * std::erfc(-std::log(2.5) / 0.6 / std::sqrt(2.0));
  const double phi_a = 0.5 * std::erfc(-std::log(0.5) / 0.6 / std::sqrt(2.0));
  EXPECT_NEAR(sp.window_mass(), phi_b - phi_a, 1e-15);
}

// The packing's per-species sums: the counts species_counts gives, and volumes that add up.
TEST(Packing, PerSpeciesSumsAddUp) {
  PackingSettings ps;
  ps.lx = ps.ly = 3.5e-6;
  ps.n_particles = 300;
  ps.seed = 5;
  PackingReport rep;
  PackingSums sums;
  Layer l = test::nio_ysz_layer();
  l.particles = 300;
  const Sample s = pack_stack({l}, test::two_materials(), ps, &rep, ProcessGroup(), &sums);
  const auto n = species_counts(l, 300, 0.0);
  ASSERT_EQ(sums.species_particles.size(), 2u);
  EXPECT_EQ(sums.species_particles[0], n[0]);
  EXPECT_EQ(sums.species_particles[1], n[1]);
  std::vector<double> v(2, 0.0);
  for (std::size_t a = 0; a < s.p.size(); ++a) v[std::size_t(s.p.species[a])] += 4.0 / 3.0 * M_PI * std::pow(s.p.radius[a], 3);
  EXPECT_NEAR(sums.species_volume[0] / v[0], 1.0, 1e-12);
  EXPECT_NEAR(sums.species_volume[1] / v[1], 1.0, 1e-12);
  EXPECT_NEAR((sums.species_volume[0] + sums.species_volume[1]) / sums.volume, 1.0, 1e-12);
}
