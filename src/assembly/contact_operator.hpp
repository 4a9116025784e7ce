#pragma once
/// K as the sum of its contacts' 3×3 blocks, applied without the assembled matrix (matrix-free K·x).
#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/process_group.hpp"

namespace sinter {

/// The operator K of a contact network held as one symmetric 3×3 block per contact: a pair contact
/// (i, j) with block C adds C at (i,i), (j,j) and −C at (i,j), (j,i), a contact with the fixed
/// ground (j = −1) adds C at (i,i), exactly as ContactAssembler assembles K. The pinned unknowns
/// of the null-space handling (apply_pinning) are applied as there: their rows and columns are
/// zero except for the diagonal, which holds `diag`. y = K x then reads 56 bytes per contact
/// instead of the 2 × 9 × 12 bytes of the two off-diagonal blocks of the CSR matrix, plus its
/// diagonal blocks and the explicit zeros of the pattern skin: the product is memory-bound.
///
/// Nodes are numbered locally: in a serial run the local numbering is the global one; in a
/// distributed run (set_layout) the rank's owned nodes come first, then its ghosts (the other ends
/// of its contacts, in increasing global order), and multiply() works on local vectors
/// [owned | ghosts] of which only the owned rows of y are K x (the ghost rows are partial sums).
class ContactOperator {
 public:
  /// Starts a new operator on n_dofs unknowns (3 per local node) with `contacts` blocks, each to
  /// be given by set().
  void begin(int n_dofs, std::size_t contacts);
  /// Distributed run: the owned node range and the ghost nodes (sorted global indices, none
  /// owned). Serial: never called (or with no ghosts and all nodes owned).
  void set_layout(const NodeRange& owned, std::vector<int> ghosts);
  /// Block k: contact (i, j) (local nodes; j = −1: the fixed ground) with block C (symmetric: its
  /// upper triangle is kept). The blocks are applied in the order of k: an order along the nodes
  /// (ContactAssembler sorts by the lower node) keeps the reads of x and writes of y local.
  void set(std::size_t k, int i, int j, const Eigen::Matrix3d& C) {
    entries_[k] = Entry{i, j, {C(0, 0), C(0, 1), C(0, 2), C(1, 1), C(1, 2), C(2, 2)}};
  }
  /// The unknowns pinned by the null-space handling (global dofs) and the diagonal value they get.
  void set_pinning(const std::vector<int>& pinned_dofs, double diag);
  /// y = K x on local vectors of n_dofs() entries (y is overwritten; see the class comment);
  /// pinned = false: K as assembled, before the null-space handling pinned it.
  void multiply(const double* x, double* y, bool pinned = true) const;
  /// Local unknowns: 3 per owned node, then 3 per ghost.
  int n_dofs() const { return n_; }
  /// Owned unknowns (the first rows of a local vector).
  int owned_dofs() const { return n_ - 3 * int(ghosts_.size()); }
  /// Ghost nodes (global indices), in the order of the local vector after the owned part.
  const std::vector<int>& ghosts() const { return ghosts_; }
  /// Changes whenever set_layout changes the ghosts (a scatter built for them must be rebuilt).
  std::uint64_t layout_version() const { return layout_version_; }
  /// Copies into `local` (n_dofs() entries) the operator's local vector of `whole`, a vector of
  /// every global node's 3 unknowns: its owned nodes, then its ghosts (in a serial run, all of it).
  void gather(const double* whole, double* local) const;
  /// Local node of global node a (−1 if neither owned nor a ghost).
  int local_node(int a) const;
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
  NodeRange owned_{0, -1};             // end < begin: serial, local = global
  std::vector<int> ghosts_;
  std::uint64_t layout_version_ = 0;
  std::vector<Entry> entries_;
  std::vector<int> pinned_;            // pinned owned unknowns (local)
  std::vector<std::size_t> touching_;  // contacts with a pinned unknown at either end
  std::vector<unsigned char> mask_;    // per local node: bit k set if its unknown k is pinned
  double diag_ = 1.0;
};

}  // namespace sinter
