#include "analysis/voxel_image.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "core/error.hpp"

namespace sinter {

namespace {

/// A sphere instance to draw (periodic images included).
struct Ball {
  Vec3 c;
  double r;
  std::uint8_t label;
};

/// Area of the zero set inside one tetrahedron with corner positions p and values f (linear interpolation).
double tet_area(const std::array<Vec3, 4>& p, const std::array<double, 4>& f) {
  int in[4], out[4], ni = 0, no = 0;
  for (int k = 0; k < 4; ++k) {
    if (f[k] > 0) in[ni++] = k;
    else out[no++] = k;
  }
  if (ni == 0 || no == 0) return 0.0;
  auto cut = [&](int a, int b) { return Vec3(p[a] + (p[b] - p[a]) * (f[a] / (f[a] - f[b]))); };
  if (ni == 1 || no == 1) {
    const int lone = ni == 1 ? in[0] : out[0];
    const int* rest = ni == 1 ? out : in;
    const Vec3 q0 = cut(lone, rest[0]), q1 = cut(lone, rest[1]), q2 = cut(lone, rest[2]);
    return 0.5 * (q1 - q0).cross(q2 - q0).norm();
  }
  // Two in, two out: a quadrilateral q0 q1 q2 q3 (in0-out0, in0-out1, in1-out1, in1-out0).
  const Vec3 q0 = cut(in[0], out[0]), q1 = cut(in[0], out[1]), q2 = cut(in[1], out[1]), q3 = cut(in[1], out[0]);
  return 0.5 * (q1 - q0).cross(q2 - q0).norm() + 0.5 * (q2 - q0).cross(q3 - q0).norm();
}

}  // namespace

double levelset_area_between(const float* lo, const float* up, int nx, int ny, double h) {
  // Cube corners: bit 0 = +x, bit 1 = +y, bit 2 = +z. Six tetrahedra around the 0–7 diagonal.
  static const int tets[6][4] = {{0, 1, 3, 7}, {0, 3, 2, 7}, {0, 2, 6, 7}, {0, 6, 4, 7}, {0, 4, 5, 7}, {0, 5, 1, 7}};
  std::array<Vec3, 8> corner;
  for (int k = 0; k < 8; ++k) corner[std::size_t(k)] = Vec3((k & 1) * h, ((k >> 1) & 1) * h, ((k >> 2) & 1) * h);
  double area = 0.0;
  for (int y = 0; y + 1 < ny; ++y)
    for (int x = 0; x + 1 < nx; ++x) {
      const std::size_t b = std::size_t(y) * nx + x;
      const double v[8] = {lo[b], lo[b + 1], lo[b + nx], lo[b + nx + 1], up[b], up[b + 1], up[b + nx], up[b + nx + 1]};
      bool pos = false, neg = false;
      for (double q : v) (q > 0 ? pos : neg) = true;
      if (!(pos && neg)) continue;
      for (const auto& t : tets) {
        const std::array<Vec3, 4> p{corner[std::size_t(t[0])], corner[std::size_t(t[1])], corner[std::size_t(t[2])],
                                    corner[std::size_t(t[3])]};
        area += tet_area(p, {v[t[0]], v[t[1]], v[t[2]], v[t[3]]});
      }
    }
  return area;
}

VoxelGrid voxel_grid(const Region& r, double voxel) {
  SINTER_VERIFY(voxel > 0, InputError, "voxel size must be > 0");
  VoxelGrid g;
  g.origin = r.lo;
  g.voxel = voxel;
  const Vec3 ext = r.hi - r.lo;
  g.nx = std::max(1, int(std::lround(ext.x() / voxel)));
  g.ny = std::max(1, int(std::lround(ext.y() / voxel)));
  g.nz = std::max(1, int(std::lround(ext.z() / voxel)));
  return g;
}

VoxelImageSummary build_voxel_image(const Sample& s, const MaterialTable& mats, const VoxelGrid& g, bool level_set,
                                    VoxelLayerSink* sink) {
  SINTER_VERIFY(mats.size() < 255, InputError, "voxel images hold at most 254 materials (uint8 labels)");
  const double h = g.voxel;
  const double band = level_set ? 2.0 * h : 0.0;
  const Vec3 lo = g.origin, hi = g.origin + Vec3(g.nx * h, g.ny * h, g.nz * h);
  std::vector<Ball> balls;
  for (std::size_t k = 0; k < s.p.size(); ++k) {
    if (mats.items[std::size_t(s.p.material[k])].phase == Phase::Fugitive) continue;
    const double r = s.p.radius[k], reach = r + band;
    const int span = s.box.periodic_xy ? 1 : 0;
    for (int ix = -span; ix <= span; ++ix)
      for (int iy = -span; iy <= span; ++iy) {
        const Vec3 c = s.p.x[k] + Vec3(ix * s.box.lx, iy * s.box.ly, 0.0);
        if (c.x() + reach < lo.x() || c.x() - reach > hi.x() || c.y() + reach < lo.y() || c.y() - reach > hi.y() ||
            c.z() + reach < lo.z() || c.z() - reach > hi.z())
          continue;
        balls.push_back({c, r, std::uint8_t(s.p.material[k] + 1)});
      }
  }
  std::sort(balls.begin(), balls.end(), [](const Ball& a, const Ball& b) { return a.c.z() - a.r < b.c.z() - b.r; });

  const std::size_t plane = std::size_t(g.nx) * g.ny;
  std::vector<std::uint8_t> label(plane), prev_label(plane);
  std::vector<float> power(plane), phi(level_set ? plane : 0), prev_phi(level_set ? plane : 0);
  std::vector<std::size_t> count(mats.size() + 1, 0);
  std::vector<std::size_t> active;
  std::size_t next = 0;
  double faces = 0.0, area = 0.0;
  const float clip = float(band);
  for (int iz = 0; iz < g.nz; ++iz) {
    const double zc = lo.z() + (iz + 0.5) * h;
    while (next < balls.size() && balls[next].c.z() - balls[next].r - band <= zc) active.push_back(next++);
    active.erase(std::remove_if(active.begin(), active.end(),
                                [&](std::size_t b) { return balls[b].c.z() + balls[b].r + band < zc; }),
                 active.end());
    std::fill(label.begin(), label.end(), std::uint8_t(0));
    std::fill(power.begin(), power.end(), std::numeric_limits<float>::max());
    if (level_set) std::fill(phi.begin(), phi.end(), -clip);
    for (std::size_t b : active) {
      const Ball& ball = balls[b];
      const double pz = zc - ball.c.z();
      const double reach = ball.r + band;
      const double rz2 = reach * reach - pz * pz;
      if (rz2 <= 0) continue;
      const double ry = std::sqrt(rz2);
      const int y0 = std::max(0, int(std::ceil((ball.c.y() - ry - lo.y()) / h - 0.5)));
      const int y1 = std::min(g.ny - 1, int(std::floor((ball.c.y() + ry - lo.y()) / h - 0.5)));
      for (int iy = y0; iy <= y1; ++iy) {
        const double py = lo.y() + (iy + 0.5) * h - ball.c.y();
        const double rr2 = rz2 - py * py;
        if (rr2 <= 0) continue;
        const double hw = std::sqrt(rr2);
        const int x0 = std::max(0, int(std::ceil((ball.c.x() - hw - lo.x()) / h - 0.5)));
        const int x1 = std::min(g.nx - 1, int(std::floor((ball.c.x() + hw - lo.x()) / h - 0.5)));
        const double d2yz = py * py + pz * pz, r2 = ball.r * ball.r;
        std::size_t q = std::size_t(iy) * g.nx + std::size_t(std::max(0, x0));
        for (int ix = x0; ix <= x1; ++ix, ++q) {
          const double px = lo.x() + (ix + 0.5) * h - ball.c.x();
          const double d2 = px * px + d2yz;
          if (level_set) phi[q] = std::max(phi[q], float(std::min(double(clip), ball.r - std::sqrt(d2))));
          const float pw = float(d2 - r2);
          if (d2 < r2 && pw < power[q]) {
            power[q] = pw;
            label[q] = ball.label;
          }
        }
      }
    }
    // Statistics: label counts, pore–solid faces (x and y in this layer, z with the previous layer).
    for (std::size_t q = 0; q < plane; ++q) ++count[label[q]];
    for (int iy = 0; iy < g.ny; ++iy)
      for (int ix = 0; ix < g.nx; ++ix) {
        const std::size_t q = std::size_t(iy) * g.nx + ix;
        const bool solid = label[q] != 0;
        if (ix + 1 < g.nx && solid != (label[q + 1] != 0)) faces += 1;
        if (iy + 1 < g.ny && solid != (label[q + g.nx] != 0)) faces += 1;
        if (iz > 0 && solid != (prev_label[q] != 0)) faces += 1;
      }
    if (level_set && iz > 0) area += levelset_area_between(prev_phi.data(), phi.data(), g.nx, g.ny, h);
    if (sink) sink->layer(iz, label.data(), level_set ? phi.data() : nullptr);
    std::swap(label, prev_label);
    if (level_set) std::swap(phi, prev_phi);
  }
  VoxelImageSummary out;
  out.grid = g;
  const double total = double(plane) * g.nz;
  for (std::size_t c : count) out.label_fraction.push_back(double(c) / total);
  out.porosity = out.label_fraction[0];
  out.surface_faces = 2.0 / 3.0 * faces * h * h / g.volume();
  out.surface_levelset = area / g.volume();
  return out;
}

}  // namespace sinter
