#include "analysis/porosity.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <thread>

#include "core/domain.hpp"
#include "core/error.hpp"
#include "parallel/partition.hpp"

namespace sinter {

namespace {
Region region_in(const Sample& s, const Region& b, double margin, double top_margin) {
  Region r;
  const Vec3& lo = b.lo;
  const Vec3& hi = b.hi;
  r.lo = Vec3(lo.x() + margin, lo.y() + margin, s.box.bottom_free ? lo.z() + top_margin : 0.0);
  const double top = s.box.top == TopMode::Plate ? s.box.top_z : hi.z() - top_margin;
  r.hi = Vec3(hi.x() - margin, hi.y() - margin, top);
  SINTER_VERIFY(r.has_volume(), InputError,
                "measuring region is empty: the lateral margin " << margin << " m is too large for the sample");
  return r;
}
}  // namespace

Region measuring_region(const Sample& s, double margin, double top_margin) {
  if (s.box.periodic_xy) {
    Region r;
    r.lo = Vec3(0, 0, 0);
    r.hi = Vec3(s.box.lx, s.box.ly, s.box.top_z);
    return r;
  }
  return region_in(s, surface_bounds(s), margin, top_margin);
}

Region whole_bounds(const Region& local, const ProcessGroup& group) {
  Region b;  // one process: -max(-x) is x exactly
  for (int k = 0; k < 3; ++k) {
    b.lo[k] = -group.max(-local.lo[k]);
    b.hi[k] = group.max(local.hi[k]);
  }
  return b;
}

Region measuring_region(const Sample& s, double margin, double top_margin, const ProcessGroup& group) {
  if (s.box.periodic_xy) return measuring_region(s, margin, top_margin);
  const Domain dom(s, group);
  const int own = dom.n_owned();
  const Region b = whole_bounds(surface_bounds(s, [own](std::size_t k) { return int(k) < own; }), dom.group());
  return region_in(s, b, margin, top_margin);
}

double PorosityMeter::porosity(const Sample& s, const Region& reg, double voxel, const std::vector<bool>& skip) {
  const Vec3 ext = reg.hi - reg.lo;
  const int nx = std::max(1, int(std::ceil(ext.x() / voxel)));
  const int ny = std::max(1, int(std::ceil(ext.y() / voxel)));
  const int nz = std::max(1, int(std::ceil(ext.z() / voxel)));
  std::size_t filled = 0;
  for (std::size_t c : solid_per_layer(s, reg, nx, ny, nz, skip)) filled += c;
  return 1.0 - double(filled) / (double(nx) * ny * nz);
}

const std::vector<std::size_t>& PorosityMeter::solid_per_layer(const Sample& s, const Region& reg, int nx, int ny,
                                                              int nz, const std::vector<bool>& skip) {
  SINTER_VERIFY(nx > 0 && ny > 0 && nz > 0, InputError, "porosity grid must have at least one voxel per axis");
  const Vec3 ext = reg.hi - reg.lo;
  const double dx = ext.x() / nx, dy = ext.y() / ny, dz = ext.z() / nz;
  const int words = (nx + 63) / 64;
  // This rank's z layers [first, last) (all of them on one process), marked in chunks of layers
  // [l0, l1) whose bits fit kChunkWords: the grid of a million-particle sample (about 110 MB) would
  // otherwise stay allocated through every step. Counts are integers: the same for any chunking.
  const int first = int(long(nz) * group_.rank() / group_.size());
  const int last = int(long(nz) * (group_.rank() + 1) / group_.size());
  const std::size_t per_layer = std::size_t(words) * ny;
  const int chunk = int(std::max<std::size_t>(1, chunk_words_ / per_layer));
  // Marks sphere (c, r) in the bits of layers [l0, l1).
  auto mark = [&](const Vec3& c, double r, int l0, int l1, std::uint64_t* bits) {
    const int z0 = std::max(l0, int(std::ceil((c.z() - r - reg.lo.z()) / dz - 0.5)));
    const int z1 = std::min(l1 - 1, int(std::floor((c.z() + r - reg.lo.z()) / dz - 0.5)));
    const int y0 = std::max(0, int(std::ceil((c.y() - r - reg.lo.y()) / dy - 0.5)));
    const int y1 = std::min(ny - 1, int(std::floor((c.y() + r - reg.lo.y()) / dy - 0.5)));
    for (int iz = z0; iz <= z1; ++iz) {
      const double pz = reg.lo.z() + (iz + 0.5) * dz - c.z();
      const double rz2 = r * r - pz * pz;
      if (rz2 <= 0) continue;
      for (int iy = y0; iy <= y1; ++iy) {
        const double py = reg.lo.y() + (iy + 0.5) * dy - c.y();
        const double rr2 = rz2 - py * py;
        if (rr2 <= 0) continue;
        const double hw = std::sqrt(rr2);
        const int x0 = std::max(0, int(std::ceil((c.x() - hw - reg.lo.x()) / dx - 0.5)));
        const int x1 = std::min(nx - 1, int(std::floor((c.x() + hw - reg.lo.x()) / dx - 0.5)));
        if (x1 < x0) continue;
        std::uint64_t* row = &bits[(std::size_t(iz - l0) * ny + iy) * words];
        const int w0 = x0 >> 6, w1 = x1 >> 6;
        const std::uint64_t m0 = ~std::uint64_t(0) << (x0 & 63);
        const std::uint64_t m1 = ~std::uint64_t(0) >> (63 - (x1 & 63));
        if (w0 == w1) row[w0] |= (m0 & m1);
        else {
          row[w0] |= m0;
          for (int w = w0 + 1; w < w1; ++w) row[w] = ~std::uint64_t(0);
          row[w1] |= m1;
        }
      }
    }
  };
  // The spheres to mark: the sample's, or for a share (Sample::share) those of every rank's own
  // particles that reach this rank's layers, sent to it by their owners (collective).
  const Domain dom(s, group_);
  if (!dom.distributed()) {
    spheres_.clear();
    for (int a = 0; a < dom.n_owned(); ++a)
      if (skip.empty() || !skip[std::size_t(a)]) {
        const Vec3& c = s.p.x[std::size_t(a)];
        spheres_.push_back({c.x(), c.y(), c.z(), s.p.radius[std::size_t(a)]});
      }
  } else {
    const int P = group_.size();
    std::vector<std::vector<char>> send(static_cast<std::size_t>(P));
    for (int a = 0; a < dom.n_owned(); ++a) {
      if (!skip.empty() && skip[std::size_t(a)]) continue;
      const Vec3& c = s.p.x[std::size_t(a)];
      const double r = s.p.radius[std::size_t(a)];
      for (int q = 0; q < P; ++q) {
        const int f = int(long(nz) * q / P), l = int(long(nz) * (q + 1) / P);
        if (f >= l || c.z() + r < reg.lo.z() + f * dz - dz || c.z() - r > reg.lo.z() + l * dz + dz) continue;
        put_bytes(send[std::size_t(q)], std::array<double, 4>{c.x(), c.y(), c.z(), r});
      }
    }
    const std::vector<char> got = group_.exchange(send);
    spheres_.resize(got.size() / (4 * sizeof(double)));
    if (!spheres_.empty()) std::memcpy(spheres_.data(), got.data(), spheres_.size() * 4 * sizeof(double));
  }
  layer_counts_.assign(std::size_t(nz), 0);
  // Chunks are marked by up to threads_ threads (one in a distributed run: a rank is a core), each
  // with its own bits, chunk k by thread k % T; every layer's count is one thread's integer, so the
  // result does not depend on the thread count.
  const int n_layers_here = std::max(0, last - first);
  const int T = group_.serial() ? std::max(1, std::min(threads_, n_layers_here)) : 1;
  const int chunk_t = std::max(1, std::min(chunk, (n_layers_here + T - 1) / T));
  const int n_chunks = n_layers_here > 0 ? (n_layers_here + chunk_t - 1) / chunk_t : 0;
  if (bits_.size() < std::size_t(T)) bits_.resize(std::size_t(T));
  for (int t = 0; t < T; ++t)
    bits_[std::size_t(t)].resize(per_layer * std::size_t(std::min(chunk_t, n_layers_here)));  // zeroed per chunk
  auto work = [&](int t) {
    std::vector<std::uint64_t>& bits = bits_[std::size_t(t)];
    for (int k = t; k < n_chunks; k += T) {
      const int l0 = first + k * chunk_t, l1 = std::min(last, l0 + chunk_t);
      std::fill(bits.begin(), bits.end(), 0);
      // The layers of the chunk hold the centres z in [zlo, zhi): a sphere reaching none is skipped.
      const double zlo = reg.lo.z() + l0 * dz, zhi = reg.lo.z() + l1 * dz;
      for (const auto& sp : spheres_) {
        const Vec3 c(sp[0], sp[1], sp[2]);
        const double r = sp[3];
        if (c.z() + r < zlo - dz || c.z() - r > zhi + dz) continue;  // mark() clamps to the chunk anyway
        if (!s.box.periodic_xy) {
          mark(c, r, l0, l1, bits.data());
          continue;
        }
        for (int ix = -1; ix <= 1; ++ix)
          for (int iy = -1; iy <= 1; ++iy) {
            const Vec3 ci = c + Vec3(ix * s.box.lx, iy * s.box.ly, 0);
            if (ci.x() + r < reg.lo.x() || ci.x() - r > reg.hi.x() || ci.y() + r < reg.lo.y() ||
                ci.y() - r > reg.hi.y())
              continue;
            mark(ci, r, l0, l1, bits.data());
          }
      }
      for (int iz = l0; iz < l1; ++iz) {
        std::size_t filled = 0;
        const std::uint64_t* w = &bits[std::size_t(iz - l0) * per_layer];
        for (std::size_t q = 0; q < per_layer; ++q) filled += std::size_t(__builtin_popcountll(w[q]));
        layer_counts_[std::size_t(iz)] = filled;
      }
    }
  };
  std::vector<std::thread> helpers;
  for (int t = 1; t < T; ++t) helpers.emplace_back(work, t);
  work(0);
  for (std::thread& h : helpers) h.join();
  group_.sum_in_place(layer_counts_);
  return layer_counts_;
}

double particle_volume_porosity(const Sample& s, const Region& r, const std::vector<bool>& skip,
                                const ProcessGroup& group) {
  SINTER_VERIFY(r.has_volume(), InputError, "porosity region has no volume");
  const double unit = std::ldexp(1.0, 50) / r.volume();  // a particle's share in 2^-50 of the region's volume
  const Domain dom(s, group);
  const std::size_t own = std::size_t(dom.n_owned());
  long solid = 0;
  for (std::size_t a = 0; a < own; ++a) {
    if ((!skip.empty() && skip[a]) || !r.contains(s.p.x[a])) continue;
    const double R = s.p.radius[a];
    solid += std::lround(4.0 / 3.0 * M_PI * R * R * R * unit);
  }
  return 1.0 - std::ldexp(double(dom.sum(solid)), -50);
}

double mean_coordination(std::size_t n, std::size_t pairs) { return n ? 2.0 * double(pairs) / double(n) : 0.0; }

}  // namespace sinter
