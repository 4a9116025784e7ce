#pragma once
/// Sparse symmetric system K V = F with 3×3 blocks per node, stored as full CSR (= CSC by symmetry).
#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace sinter {

/// A scalar CSR matrix with 32-bit indices (shared by the CHOLMOD, PETSc and Eigen backends).
struct CsrMatrix {
  int n = 0;
  std::vector<int> rowptr;  ///< n + 1 entries
  std::vector<int> col;     ///< column indices, sorted within a row
  std::vector<double> val;
  std::uint64_t pattern_version = 0;  ///< changes whenever rowptr/col change
  /// y = A x
  void multiply(const Eigen::VectorXd& x, Eigen::VectorXd& y) const;
};

/// Node-level sparsity: node (particle or plate) adjacency with 3×3 blocks, and the block offsets.
class BlockPattern {
 public:
  /// Builds the pattern for n_nodes nodes and the undirected node edges (a, b), a != b.
  void build(int n_nodes, const std::vector<std::pair<int, int>>& edges, CsrMatrix& m);
  /// Offset, in CsrMatrix::val, of the first entry of block (I, J) in row 3I; row 3I+r starts at
  /// offset(I,J) + r * row_stride(I).
  int offset(int I, int J) const;
  /// True if block (I, J) is in the pattern.
  bool has(int I, int J) const;
  int row_stride(int I) const { return 3 * int(nbr_start_[I + 1] - nbr_start_[I]); }
  int n_nodes() const { return n_nodes_; }

 private:
  int n_nodes_ = 0;
  std::vector<int> nbr_start_;  // CSR over nodes (sorted neighbour lists including self)
  std::vector<int> nbr_;
  std::vector<int> row0_;       // first scalar offset of each node's row 3I
};

/// Adds the 3×3 matrix B into block (I, J) of m.
inline void add_block(CsrMatrix& m, const BlockPattern& p, int I, int J, const Eigen::Matrix3d& B) {
  const int off = p.offset(I, J), stride = p.row_stride(I);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m.val[off + r * stride + c] += B(r, c);
}

}  // namespace sinter
