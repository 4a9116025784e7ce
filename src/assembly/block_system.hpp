#pragma once
/// Sparse symmetric system K V = F with 3×3 blocks per node, stored as full CSR (= CSC by symmetry).
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "core/process_group.hpp"

namespace sinter {

/// A scalar CSR matrix with 32-bit indices (shared by the CHOLMOD, PETSc and Eigen backends): the
/// rows [row0, row0 + rows()) of an n × n matrix (all of it in a serial run; in a distributed run
/// each process holds the rows of the nodes it owns, with global column indices).
struct CsrMatrix {
  int n = 0;                ///< global dimension (rows = columns)
  int row0 = 0;             ///< global index of the first row held
  std::vector<int> rowptr;  ///< rows() + 1 entries
  std::vector<int> col;     ///< global column indices, sorted within a row
  std::vector<double> val;
  std::uint64_t pattern_version = 0;  ///< changes whenever rowptr/col change
  int rows() const { return rowptr.empty() ? 0 : int(rowptr.size()) - 1; }
  bool all_rows() const { return row0 == 0 && rows() == n; }
  /// y = A x for the rows held: x has n entries, y gets rows() (y[k] is row row0 + k).
  void multiply(const Eigen::VectorXd& x, Eigen::VectorXd& y) const;
};

/// Node-level sparsity: node (particle or plate) adjacency with 3×3 blocks, and the block offsets.
class BlockPattern {
 public:
  /// Builds the pattern for n_nodes nodes and the undirected node edges (a, b), a != b, keeping
  /// the block rows of the nodes in `owned` only (all of them by default, begin < 0).
  void build(int n_nodes, const std::vector<std::pair<int, int>>& edges, CsrMatrix& m, NodeRange owned = {-1, -1});
  /// Offset, in CsrMatrix::val, of the first entry of block (I, J) in row 3I (I owned); row 3I+r
  /// starts at offset(I,J) + r * row_stride(I).
  int offset(int I, int J) const;
  /// True if block (I, J) is in the pattern (false when I is not owned).
  bool has(int I, int J) const;
  int row_stride(int I) const { return 3 * int(nbr_start_[I - owned_.begin + 1] - nbr_start_[I - owned_.begin]); }
  /// The owned nodes I whose block row holds block (I, J), J itself included when owned, in
  /// ascending order (appended to rows). J may be any node: for a node owned elsewhere they come
  /// from the pattern's record of the edges that cross to other ranks.
  void rows_with_block(int J, std::vector<int>& rows) const;
  int n_nodes() const { return n_nodes_; }
  const NodeRange& owned() const { return owned_; }

 private:
  int n_nodes_ = 0;
  NodeRange owned_;
  std::vector<int> nbr_start_;  // CSR over the owned nodes (sorted neighbour lists including self)
  std::vector<int> nbr_;
  std::vector<int> row0_;       // first scalar offset of each owned node's row 3I
  std::vector<std::pair<int, int>> foreign_;  // (J not owned, I owned) for each block (I, J), sorted
};

/// Adds the 3×3 matrix B into block (I, J) of m.
inline void add_block(CsrMatrix& m, const BlockPattern& p, int I, int J, const Eigen::Matrix3d& B) {
  const int off = p.offset(I, J), stride = p.row_stride(I);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m.val[off + r * stride + c] += B(r, c);
}

}  // namespace sinter
