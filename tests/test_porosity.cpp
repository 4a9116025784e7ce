// Porosity of sphere unions on the voxel grid against closed forms, with the observed order in the
// voxel size.
#include <gtest/gtest.h>

#include <cmath>

#include "analysis/porosity.hpp"

using namespace sinter;

namespace {
// Union volume of two spheres of radius r at distance d (lens subtracted once).
double union_two(double r, double d) {
  const double lens = M_PI * (4 * r + d) * std::pow(2 * r - d, 2) / 12.0;
  return 2 * 4.0 / 3.0 * M_PI * r * r * r - lens;
}
}  // namespace

TEST(Porosity, TwoOverlappingSpheresInABox) {
  const double r = 1.0, d = 1.6;
  Sample s;
  s.box.periodic_xy = false;
  s.p.add(0, Vec3(0, 0, 0), r, 0, 0, 0);
  s.p.add(1, Vec3(d, 0, 0), r, 0, 0, 0);
  Region box;
  box.lo = Vec3(-1.5, -1.5, -1.5);
  box.hi = Vec3(d + 1.5, 1.5, 1.5);
  const double exact = 1.0 - union_two(r, d) / box.volume();
  PorosityMeter m;
  double err[3];
  for (int k = 0; k < 3; ++k) {
    const double voxel = 0.2 / std::pow(2.0, k);
    err[k] = std::abs(m.porosity(s, box, voxel) - exact);
  }
  EXPECT_LT(err[2], 5e-4);  // voxel = R/20
  const double order = std::log2(err[0] / err[2]) / 2.0;
  std::printf("porosity errors %.2e %.2e %.2e, observed order %.2f\n", err[0], err[1], err[2], order);
  EXPECT_GT(order, 1.5);
}

TEST(Porosity, PeriodicImagesAreCounted) {
  // A sphere straddling the periodic x boundary counts as fully inside the periodic box.
  Sample s;
  s.box.periodic_xy = true;
  s.box.lx = s.box.ly = 4.0;
  s.box.top_z = 4.0;
  s.p.add(0, Vec3(0.1, 2.0, 2.0), 1.0, 0, 0, 0);
  PorosityMeter m;
  const double eps = m.porosity(s, measuring_region(s, 0.0, 0.0), 0.02);
  EXPECT_NEAR(eps, 1.0 - 4.0 / 3.0 * M_PI / 64.0, 2e-4);
}

TEST(Porosity, MeasuringRegionExcludesTheMargin) {
  Sample s;
  s.box.periodic_xy = false;
  s.box.top = TopMode::Plate;
  s.box.top_z = 10.0;
  s.p.add(0, Vec3(1, 1, 1), 1.0, 0, 0, 0);
  s.p.add(1, Vec3(9, 5, 1), 1.0, 0, 0, 0);
  const Region r = measuring_region(s, 0.5, 0.0);
  EXPECT_DOUBLE_EQ(r.lo.x(), 0.5);
  EXPECT_DOUBLE_EQ(r.hi.x(), 9.5);
  EXPECT_DOUBLE_EQ(r.lo.y(), 0.5);
  EXPECT_DOUBLE_EQ(r.hi.y(), 5.5);
  EXPECT_DOUBLE_EQ(r.hi.z(), 10.0);
}

// The grid is marked in chunks of z layers that fit a bounded buffer (a million-particle grid would
// otherwise stay allocated through the run), by one or more threads: every chunking and thread count
// gives the same layer counts as one chunk on one thread.
TEST(Porosity, ChunkedMarkingCountsTheSameVoxels) {
  for (const bool periodic : {false, true}) {
    Sample s;
    s.box.periodic_xy = periodic;
    s.box.lx = s.box.ly = 10.0;
    std::uint64_t seed = 12345;
    auto uniform = [&seed] {  // a fixed LCG: the same spheres on every platform
      seed = seed * 6364136223846793005ull + 1442695040888963407ull;
      return double(seed >> 11) / double(1ull << 53);
    };
    for (int k = 0; k < 300; ++k)
      s.p.add(k, Vec3(10 * uniform(), 10 * uniform(), 12 * uniform()), 0.4 + 0.6 * uniform(), 0, 0, 0);
    Region box;
    box.lo = Vec3(0, 0, 0);
    box.hi = Vec3(10, 10, 12);
    const int nx = 150, ny = 150, nz = 180;
    PorosityMeter whole;
    whole.set_threads(1);
    const std::vector<std::size_t> ref = whole.solid_per_layer(s, box, nx, ny, nz);
    std::size_t solid = 0;
    for (std::size_t c : ref) solid += c;
    EXPECT_GT(solid, std::size_t(nx) * ny * nz / 10);  // the spheres fill a good part of the box
    const std::size_t per_layer = std::size_t((nx + 63) / 64) * ny;
    for (const std::size_t words : {std::size_t(1), per_layer, 3 * per_layer, 7 * per_layer + 5})
      for (const int threads : {1, 2, 3}) {
        PorosityMeter m;
        m.set_chunk_words(words);
        m.set_threads(threads);
        EXPECT_EQ(m.solid_per_layer(s, box, nx, ny, nz), ref)
            << "periodic " << periodic << ", chunk " << words << ", threads " << threads;
      }
  }
}

// The porosity from the particles' volumes against exact geometry: a simple cubic lattice of n³
// spheres of radius R, spacing d, centred in the cells of the region [0, n d]³ (the outer spheres
// cross its faces, and count wholly). Apart (d = 2.2 R) the union of the spheres (PorosityMeter,
// which clips them at the faces) holds less solid only by the clipped caps; overlapping (d = 1.6 R,
// no three spheres sharing a point since d/√2 > R) it also loses the lens of every bonded pair,
// 3 per cell: the union porosity is higher by those lenses, and the volumes' value is unchanged by them.
TEST(Porosity, ParticleVolumesCountEachParticleWhole) {
  const double R = 1.0;
  const int n = 6;
  for (const double d : {2.2, 1.6}) {
    Sample s;
    s.box.periodic_xy = false;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        for (int k = 0; k < n; ++k)
          s.p.add(long(s.p.size()), Vec3((i + 0.5) * d, (j + 0.5) * d, (k + 0.5) * d), R, 0, 0, 0);
    Region box;
    box.lo = Vec3(0, 0, 0);
    box.hi = Vec3(n * d, n * d, n * d);
    const double exact = 1.0 - n * n * n * (4.0 / 3.0) * M_PI * R * R * R / std::pow(n * d, 3);
    EXPECT_NEAR(particle_volume_porosity(s, box), exact, 1e-12) << "d " << d;
    // Leaving particles out, or a region holding no centre, counts them as pore.
    std::vector<bool> skip(s.p.size(), false);
    for (std::size_t a = 0; a < skip.size(); a += 2) skip[a] = true;
    EXPECT_NEAR(particle_volume_porosity(s, box, skip), 1.0 - 0.5 * (1.0 - exact), 1e-12) << "d " << d;
    Region empty = box;
    empty.hi.x() = 0.4 * d;
    EXPECT_EQ(particle_volume_porosity(s, empty), 1.0);
    // The union: each sphere's volume inside the box minus the lenses.
    PorosityMeter meter;
    const double union_eps = meter.porosity(s, box, d / 40.0);
    const double c = d / 2.0 < R ? R - d / 2.0 : 0.0;  // height of a cap outside a face (0 when apart)
    const double cap = M_PI * c * c * (3.0 * R - c) / 3.0;
    const double lens = d < 2.0 * R ? M_PI * (4.0 * R + d) * std::pow(2.0 * R - d, 2) / 12.0 : 0.0;
    const double outer_faces = 6.0 * n * n;  // sphere faces crossing the box's faces
    const double inner_pairs = 3.0 * n * n * (n - 1);
    const double solid = n * n * n * (4.0 / 3.0) * M_PI * R * R * R - outer_faces * cap - inner_pairs * lens;
    EXPECT_NEAR(union_eps, 1.0 - solid / std::pow(n * d, 3), 2e-3) << "d " << d;
    if (d < 2.0 * R) EXPECT_GT(union_eps - particle_volume_porosity(s, box), 0.05) << "d " << d;
  }
}
