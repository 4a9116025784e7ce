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
