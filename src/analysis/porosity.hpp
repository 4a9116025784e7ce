#pragma once
/// Porosity of a sphere packing: 1 − (union volume of the spheres inside a box region) / (region
/// volume). The union is measured on a grid of voxel centres: each sphere marks the centres it
/// covers row by row (exact in x within a row), so overlaps are never counted twice. The estimate is
/// unbiased for random placement; its error shrinks as O(voxel^2) for smooth union surfaces
/// (checked in tests/test_porosity.cpp against closed forms).
#include <array>
#include <cstdint>
#include <vector>

#include "core/sample.hpp"
#include "core/process_group.hpp"

namespace sinter {

/// An axis-aligned box region, m.
struct Region {
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();
  double volume() const { return (hi - lo).prod(); }
  /// Whether point p lies in the half-open box [lo, hi).
  bool contains(const Vec3& p) const {
    return p.x() >= lo.x() && p.x() < hi.x() && p.y() >= lo.y() && p.y() < hi.y() && p.z() >= lo.z() && p.z() < hi.z();
  }
  /// Whether the box has a positive extent along every axis.
  bool has_volume() const { return hi.x() > lo.x() && hi.y() > lo.y() && hi.z() > lo.z(); }
};

/// Bounding box of the surfaces of the particles i with keep(i) true (an inverted box if none).
template <class Keep>
Region surface_bounds(const Sample& s, Keep&& keep) {
  Region b;
  b.lo = Vec3::Constant(1e300);
  b.hi = Vec3::Constant(-1e300);
  for (std::size_t k = 0; k < s.p.size(); ++k)
    if (keep(k)) {
      b.lo = b.lo.cwiseMin(s.p.x[k] - Vec3::Constant(s.p.radius[k]));
      b.hi = b.hi.cwiseMax(s.p.x[k] + Vec3::Constant(s.p.radius[k]));
    }
  return b;
}

/// Bounding box of all particle surfaces.
inline Region surface_bounds(const Sample& s) {
  return surface_bounds(s, [](std::size_t) { return true; });
}

/// Measuring region of docs/physics.md §7: periodic samples use the whole box; samples with free lateral
/// surfaces use the bounding box of the particle surfaces shrunk by lateral_margin (m) on each side,
/// from z = 0 to the top plate (or to the highest particle surface minus top_margin when top is free).
Region measuring_region(const Sample& s, double lateral_margin, double top_margin);
/// The same for a sample that may be one rank's share (Sample::share): the bounds of the whole sample
/// (collective then).
Region measuring_region(const Sample& s, double lateral_margin, double top_margin, const ProcessGroup& group);
/// The box holding every rank's box (collective; serial: local itself).
Region whole_bounds(const Region& local, const ProcessGroup& group);

/// Reusable porosity evaluator (keeps its bit buffers, at most kChunkWords each, between calls). On a
/// process group of several ranks (set_group) each rank marks a slab of the z layers and the layer
/// counts are summed: the same integers, hence the same porosity, as one process; every call is then
/// collective. The sample may be the whole one on every rank or each rank's share (Sample::share):
/// each rank's own particles are then sent to the ranks whose layers they reach.
class PorosityMeter {
 public:
  void set_group(const ProcessGroup& g) { group_ = g; }
  const ProcessGroup& group() const { return group_; }
  /// Largest bit buffer in 64-bit words per thread (default kChunkWords; a smaller one only makes
  /// more chunks).
  void set_chunk_words(std::size_t words) { chunk_words_ = words; }
  /// Threads that mark the chunks of one process (default 2; a distributed run uses 1 per rank).
  /// The counts are the same for any number.
  void set_threads(int n) { threads_ = n; }
  /// Porosity in region r using voxels of edge ~ voxel (m); periodic x/y images when s is periodic.
  /// Particles with skip[i] true count as pore (skip may be empty).
  double porosity(const Sample& s, const Region& r, double voxel, const std::vector<bool>& skip = {});

  /// Marks the union of the spheres on an nx × ny × nz grid of voxel centres tiling r and returns
  /// the number of solid voxel centres in each z layer (index 0 at r.lo.z). Particles with
  /// skip[i] true are left out (skip may be empty).
  const std::vector<std::size_t>& solid_per_layer(const Sample& s, const Region& r, int nx, int ny, int nz,
                                                  const std::vector<bool>& skip = {});

 private:
  /// Largest bit buffer (64-bit words, 4 MB): the grid is marked in chunks of z layers that fit it.
  static constexpr std::size_t kChunkWords = std::size_t(1) << 19;
  std::size_t chunk_words_ = kChunkWords;
  int threads_ = 2;
  std::vector<std::vector<std::uint64_t>> bits_;  // one bit buffer per thread
  std::vector<std::size_t> layer_counts_;
  std::vector<std::array<double, 4>> spheres_;  // the spheres (centre, radius, m) to mark: the own ones, or a share's that reach its layers
  ProcessGroup group_;
};

/// Porosity from the particles' own volumes in region r: 1 − Σ (4/3)π R_i³ over the particles whose
/// centres lie in r (skip[i] true: left out) / the volume of r. Each particle keeps its volume as it
/// sinters, so this is the porosity that conservation of mass gives, the one the sample's shrinkage
/// implies; the union of the overlapping spheres (PorosityMeter) counts the lens where two spheres
/// overlap once, and so holds less solid as bonds grow. A particle straddling r's boundary counts
/// wholly or not at all (an error of order R/L for a region of size L, zero on average). Each
/// particle's share is rounded to a multiple of 2^-50 of r's volume and summed as an integer, so
/// the value is the same on any number of processes. A share (Sample::share) counts its own
/// particles, summed over group (collective).
double particle_volume_porosity(const Sample& s, const Region& r, const std::vector<bool>& skip = {},
                                const ProcessGroup& group = ProcessGroup());

/// Mean coordination number: 2 × particle–particle contacts / particles.
double mean_coordination(std::size_t n_particles, std::size_t n_pair_contacts);

}  // namespace sinter
