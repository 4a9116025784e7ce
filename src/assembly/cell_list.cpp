#include "assembly/cell_list.hpp"

#include <algorithm>
#include <cmath>

namespace sinter {

void CellList::build(const std::vector<Vec3>& x, double cell, bool periodic, double lx, double ly) {
  Vec3 lo = Vec3::Constant(0.0), hi = Vec3::Constant(0.0);
  if (!x.empty()) {
    lo = hi = x[0];
    for (const auto& p : x) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  }
  build(x, cell, periodic, lx, ly, lo, hi, x.size());
}

void CellList::build(const std::vector<Vec3>& x, double cell, bool periodic, double lx, double ly, Vec3 lo, Vec3 hi,
                     std::size_t n_cap) {
  periodic_ = periodic;
  lx_ = lx;
  ly_ = ly;
  if (periodic) {
    lo.x() = 0;
    lo.y() = 0;
    hi.x() = lx;
    hi.y() = ly;
  }
  lo_ = lo;
  auto ncells = [&](double len) { return std::max(1, int(std::floor(len / cell))); };
  // Guard against a huge grid from a stray particle: cap cells at ~ 8 per particle.
  nx_ = ncells(hi.x() - lo.x());
  ny_ = ncells(hi.y() - lo.y());
  nz_ = ncells(hi.z() - lo.z());
  const double cap = 8.0 * double(std::max<std::size_t>(n_cap, 1));
  while (double(nx_) * ny_ * nz_ > cap) {
    nx_ = std::max(1, nx_ / 2);
    ny_ = std::max(1, ny_ / 2);
    nz_ = std::max(1, nz_ / 2);
  }
  cell_x_ = std::max(hi.x() - lo.x(), cell) / nx_;
  cell_y_ = std::max(hi.y() - lo.y(), cell) / ny_;
  cell_z_ = std::max(hi.z() - lo.z(), cell) / nz_;
  if (!periodic) {  // non-periodic: the last cell absorbs the upper bound
    cell_x_ = (hi.x() - lo.x()) / nx_ + 1e-300;
    cell_y_ = (hi.y() - lo.y()) / ny_ + 1e-300;
  }
  cell_z_ = (hi.z() - lo.z()) / nz_ + 1e-300;
  const int ncell = nx_ * ny_ * nz_;
  start_.assign(ncell + 1, 0);
  cell_.resize(x.size());
  for (std::size_t p = 0; p < x.size(); ++p) {
    cell_[p] = cell_of(x[p]);
    ++start_[cell_[p] + 1];
  }
  for (int c = 0; c < ncell; ++c) start_[c + 1] += start_[c];
  order_.resize(x.size());
  std::vector<int> fill(start_.begin(), start_.end() - 1);
  for (std::size_t p = 0; p < x.size(); ++p) order_[fill[cell_[p]]++] = int(p);
}

int CellList::cell_of(const Vec3& p) const {
  auto idx = [](double v, double lo, double w, int n, bool wrap) {
    int k = int(std::floor((v - lo) / w));
    if (wrap) {
      k %= n;
      if (k < 0) k += n;
      return k;
    }
    return std::clamp(k, 0, n - 1);
  };
  const int cx = idx(p.x(), lo_.x(), cell_x_, nx_, periodic_);
  const int cy = idx(p.y(), lo_.y(), cell_y_, ny_, periodic_);
  const int cz = idx(p.z(), lo_.z(), cell_z_, nz_, false);
  return (cz * ny_ + cy) * nx_ + cx;
}

}  // namespace sinter
