#pragma once
/// K as the sum of its contacts' 3×3 blocks, applied without the assembled matrix (matrix-free K·x).
#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <vector>

namespace sinter {

/// The operator K of a contact network held as one symmetric 3×3 block per contact: a pair contact
/// (i, j) with block C adds C at (i,i), (j,j) and −C at (i,j), (j,i), a contact with the fixed
/// ground (j = −1) adds C at (i,i), exactly as ContactAssembler assembles K. The pinned unknowns
/// of the null-space handling (apply_pinning) are applied as there: their rows and columns are
/// zero except for the diagonal, which holds `diag`. y = K x then reads 56 bytes per contact
/// instead of the 2 × 9 × 12 bytes of the two off-diagonal blocks of the CSR matrix, plus its
/// diagonal blocks and the explicit zeros of the pattern skin: the product is memory-bound.
class ContactOperator {
 public:
  /// Starts a new operator on n_dofs unknowns (3 per node); room for `contacts` blocks.
  void begin(int n_dofs, std::size_t contacts);
  /// Appends contact (i, j) (nodes; j = −1: the fixed ground) with block C (symmetric: its upper
  /// triangle is kept).
  void add(int i, int j, const Eigen::Matrix3d& C) {
    entries_.push_back(Entry{i, j, {C(0, 0), C(0, 1), C(0, 2), C(1, 1), C(1, 2), C(2, 2)}});
  }
  /// The unknowns pinned by the null-space handling and the diagonal value they get.
  void set_pinning(const std::vector<int>& pinned_dofs, double diag);
  /// y = K x (x, y: n_dofs() entries; y is overwritten).
  void multiply(const double* x, double* y) const;
  int n_dofs() const { return n_; }
  std::size_t size() const { return entries_.size(); }
  bool empty() const { return entries_.empty(); }
  /// Frees the blocks.
  void release();

 private:
  struct Entry {
    int i, j;
    std::array<double, 6> c;  // C00 C01 C02 C11 C12 C22
  };
  /// f = C d.
  static void apply(const Entry& e, const double* d, double* f) {
    f[0] = e.c[0] * d[0] + e.c[1] * d[1] + e.c[2] * d[2];
    f[1] = e.c[1] * d[0] + e.c[3] * d[1] + e.c[4] * d[2];
    f[2] = e.c[2] * d[0] + e.c[4] * d[1] + e.c[5] * d[2];
  }
  int n_ = 0;
  std::vector<Entry> entries_;
  std::vector<int> pinned_;            // pinned unknowns
  std::vector<std::size_t> touching_;  // contacts with a pinned unknown at either end
  std::vector<unsigned char> mask_;    // per node: bit k set if unknown 3·node + k is pinned
  double diag_ = 1.0;
};

}  // namespace sinter
