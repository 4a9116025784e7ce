#pragma once
/// Cell-list neighbour search for spheres, optionally periodic in x and y.
#include <algorithm>
#include <utility>
#include <vector>

#include "core/sample.hpp"

namespace sinter {

/// Bins particle centres into cubic cells; enumerates candidate pairs within one cell of each other.
class CellList {
 public:
  /// Builds the bins. cell >= the largest pair interaction distance (m).
  /// If periodic, x and y wrap on [0, lx) × [0, ly); otherwise bounds are taken from the positions.
  void build(const std::vector<Vec3>& x, double cell, bool periodic, double lx, double ly);
  /// The same on a given grid: the bounds lo, hi of the centres (x and y replaced by [0, lx) ×
  /// [0, ly) if periodic) and the particle count that caps the number of cells, those of a whole
  /// sample, so that the ranks of a distributed one bin their particles on the whole's grid.
  void build(const std::vector<Vec3>& x, double cell, bool periodic, double lx, double ly, Vec3 lo, Vec3 hi,
             std::size_t n_cap);

  /// Calls fn(i, j, d) once for every pair i < j in neighbouring cells; d = x_j − x_i (minimum image).
  template <class Fn>
  void for_each_pair(const std::vector<Vec3>& x, Fn&& fn) const {
    for_each_pair(x, nullptr, fn);
  }
  /// The same, but skips the pairs of two cells that both have wanted[c] == 0 (wanted: one flag per
  /// cell, see cells() and cell_of_particle; nullptr = every cell). The pairs kept come in the order
  /// of the unfiltered enumeration.
  template <class Fn>
  void for_each_pair(const std::vector<Vec3>& x, const std::vector<char>* wanted, Fn&& fn) const {
    for_each_pair(x, 0, cells(), wanted, fn);
  }
  /// The pairs whose first cell (the lower cell index of the two) is in [c_begin, c_end), in the
  /// order of the whole enumeration: the ranges of consecutive parts, one after the other, give
  /// every pair once in the same order as one call over all cells.
  template <class Fn>
  void for_each_pair(const std::vector<Vec3>& x, int c_begin, int c_end, const std::vector<char>* wanted,
                     Fn&& fn) const;
  /// Part `part` of `parts` consecutive ranges of cells holding near-equal numbers of particles.
  std::pair<int, int> cell_range(int part, int parts) const {
    const long n = long(order_.size());
    auto first = [&](int q) {  // the first cell whose particles start at or after n·q/parts
      if (q >= parts) return cells();
      return int(std::lower_bound(start_.begin(), start_.end() - 1, int(n * q / parts)) - start_.begin());
    };
    return {part == 0 ? 0 : first(part), first(part + 1)};
  }
  /// Number of cells, and the cell of particle i (as binned by build).
  int cells() const { return nx_ * ny_ * nz_; }
  int cell_of_particle(int i) const { return cell_[std::size_t(i)]; }
  /// The particle indices in cell order (by cell, then by index).
  const std::vector<int>& particles_by_cell() const { return order_; }

 private:
  int cell_of(const Vec3& p) const;
  int nx_ = 1, ny_ = 1, nz_ = 1;
  double cell_x_ = 1, cell_y_ = 1, cell_z_ = 1;
  Vec3 lo_ = Vec3::Zero();
  bool periodic_ = false;
  double lx_ = 0, ly_ = 0;
  std::vector<int> start_;  // nx*ny*nz + 1
  std::vector<int> order_;  // particle indices sorted by cell
  std::vector<int> cell_;   // cell of each particle
};

template <class Fn>
void CellList::for_each_pair(const std::vector<Vec3>& x, int c_begin, int c_end, const std::vector<char>* wanted,
                             Fn&& fn) const {
  for (int c = c_begin; c < c_end; ++c) {
    const bool want_c = !wanted || (*wanted)[std::size_t(c)];
    const int cz = c / (nx_ * ny_), cy = (c / nx_) % ny_, cx = c % nx_;
    for (int dz = -1; dz <= 1; ++dz) {
      const int z2 = cz + dz;
      if (z2 < 0 || z2 >= nz_) continue;
      for (int dy = -1; dy <= 1; ++dy) {
        int y2 = cy + dy;
        if (periodic_) { y2 = (y2 + ny_) % ny_; if (ny_ < 3 && dy != 0 && y2 == cy) continue; }
        else if (y2 < 0 || y2 >= ny_) continue;
        for (int dx = -1; dx <= 1; ++dx) {
          int x2 = cx + dx;
          if (periodic_) { x2 = (x2 + nx_) % nx_; if (nx_ < 3 && dx != 0 && x2 == cx) continue; }
          else if (x2 < 0 || x2 >= nx_) continue;
          const int c2 = (z2 * ny_ + y2) * nx_ + x2;
          if (c2 < c || (!want_c && !(*wanted)[std::size_t(c2)])) continue;
          // With fewer than 3 cells along a periodic axis two offsets can hit the same neighbour.
          if (periodic_ && ((nx_ == 2 && dx == 1) || (ny_ == 2 && dy == 1))) continue;
          for (int a = start_[c]; a < start_[c + 1]; ++a) {
            const int pi = order_[a];
            for (int b = (c2 == c ? a + 1 : start_[c2]); b < start_[c2 + 1]; ++b) {
              const int pj = order_[b];
              Vec3 d = x[pj] - x[pi];
              if (periodic_) {
                d.x() -= lx_ * std::round(d.x() / lx_);
                d.y() -= ly_ * std::round(d.y() / ly_);
              }
              if (pi < pj) fn(pi, pj, d);
              else fn(pj, pi, Vec3(-d));
            }
          }
        }
      }
    }
  }
}

}  // namespace sinter
