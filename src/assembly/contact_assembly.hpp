#pragma once
/// Assembly of per-contact 3×3 blocks into the global system K V = F (E7); knows no physics.
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <functional>
#include <vector>

#include "assembly/block_system.hpp"
#include "assembly/cell_list.hpp"
#include "assembly/contact_network.hpp"
#include "assembly/contact_operator.hpp"

namespace sinter {

/// What a contact model returns for one contact: the block C and the constant force f on i.
/// The assembler adds C at (i,i), (j,j), −C at (i,j), (j,i), and f to F_i, −f to F_j.
struct ContactBlock {
  Eigen::Matrix3d C;
  Eigen::Vector3d f;
};

/// Appends the node pairs (particles 0..N−1, plate N) whose surfaces are closer than `skin` (m) and
/// are not necessarily bonded: pairs of particles, and particles near a plate top.
void near_pairs(const Sample& s, double skin, std::vector<std::pair<int, int>>& edges);

/// Owns the block sparsity pattern of a contact network and reuses it across steps.
/// Nodes: particles 0..N−1, plate node N; bottom-plane contacts couple to the fixed ground.
/// The pattern holds every bonded pair plus every pair whose surfaces are closer than a skin
/// (stored as explicit zeros), so a new contact usually falls inside it: the pattern, and with it
/// the solvers' symbolic analyses, then survive contact formation.
/// In a distributed run (a process group of several ranks) each rank assembles the block rows of
/// the nodes it owns (ProcessGroup::owned_nodes), from the contacts that touch them: a contact
/// between two ranks is evaluated on both, each adding its own rows. prepare() is then collective.
/// The sample may be the whole one on every rank or each rank's share (Sample::share): the rows,
/// columns and F are then numbered by the whole sample's global nodes all the same.
class ContactAssembler {
 public:
  /// skin: extra gap (m) of the pairs added to the pattern when it is (re)built; 0 = bonds only.
  explicit ContactAssembler(double skin = 0.0) : skin_(skin) {}
  void set_skin(double skin) { skin_ = skin; }
  /// The processes the rows are split over (default: one process, all rows); forces a rebuild.
  void set_group(const ProcessGroup& g) {
    group_ = g;
    invalidate();
  }
  const ProcessGroup& group() const { return group_; }
  /// Makes the pattern cover every contact of net (rebuilding it, with the current near pairs of s,
  /// only if some contact is outside) and recomputes the block offsets when the topology changed.
  /// before_rebuild, if given, runs just before a rebuild frees K's arrays and builds new ones: a
  /// solver that works on K's arrays in place (PETSc) lets go of them and of its preconditioner there.
  void prepare(const Sample& s, const ContactNetwork& net, const std::function<void()>& before_rebuild = {});
  /// The nodes whose rows this process assembles (all of them in a serial run).
  const NodeRange& owned() const { return pattern_.owned(); }
  /// Forces a rebuild at the next prepare() (a resumed run then sees the same pattern).
  void invalidate() { n_particles_ = -1; }
  /// As invalidate(), and frees K and the contacts' offsets now (a solver using K's arrays must have
  /// let go of them: LinearSolver::release).
  void release();
  /// Number of pattern rebuilds so far.
  long rebuilds() const { return rebuilds_; }
  /// Zeros K and F, then adds eval(c) for every contact c that touches an owned node (every contact
  /// in a serial run); F gets the owned nodes' entries only (the others stay zero). From a share
  /// (Sample::share), F holds K's rows only (F[k] is row K.row0 + k).
  template <class Eval>
  void assemble(const ContactNetwork& net, Eval&& eval, Eigen::VectorXd& F);
  CsrMatrix& matrix() { return K_; }
  const CsrMatrix& matrix() const { return K_; }
  /// K's block pattern (valid after prepare()).
  const BlockPattern& pattern() const { return pattern_; }
  /// Whether assemble() also records K as its contacts' blocks (the matrix-free operator; in a
  /// distributed run the contacts that touch an owned node, in the operator's local numbering).
  void set_record_operator(bool on) {
    record_op_ = on;
    invalidate();
  }
  /// Whether K leaves out the plate's off-diagonal blocks (those coupling the top plate to the
  /// particles), keeping its diagonal block and the plate's share of its particles' diagonal
  /// blocks: K is then a preconditioning matrix only, and the true K·x comes from the contact
  /// operator (set_record_operator), which keeps every block. Forces a rebuild.
  void set_decouple_plate(bool on) {
    decouple_plate_ = on;
    invalidate();
  }
  bool decouple_plate() const { return decouple_plate_; }
  /// K as its contacts' blocks, from the last assemble() (empty unless recorded).
  ContactOperator& contact_operator() { return op_; }
  const ContactOperator& contact_operator() const { return op_; }
  int n_dofs() const { return K_.n; }

 private:
  struct Offsets {
    int ii, jj, ij, ji, si, sj;  // value offsets of the four blocks and row strides; < 0: not held here
  };
  BlockPattern pattern_;
  CsrMatrix K_;
  std::vector<Offsets> off_;
  std::vector<int> node_j_;
  std::vector<int> local_;  // distributed run: the contacts touching an owned node, in order
  std::vector<int> op_i_, op_j_;  // distributed run, recording: local_'s ends in the operator's numbering
  std::vector<int> op_pos_;       // recording: each assembled contact's place in the operator
  std::vector<int> op_start_;     // recording: the counting sort's buckets (kept, not reallocated per step)
  int op_nodes_ = 0;              // recording: nodes of the operator's numbering (owned, then ghosts)
  ProcessGroup group_;
  ContactOperator op_;
  bool record_op_ = false;
  bool decouple_plate_ = false;
  std::vector<int> gi_, gj_;  // a share (Sample::share): the contacts' ends as global nodes (gj_: plate N, ground −1)
  bool share_ = false;
  /// Whether a contact's second end j (plate `plate`, ground −1) has blocks coupling it to the
  /// first in K: not the ground, and not the plate when it is decoupled.
  bool couples(int j, int plate) const { return j >= 0 && !(decouple_plate_ && j == plate); }
  /// The global node of contact c's first particle.
  int end_i(const ContactNetwork& net, std::size_t c) const { return share_ ? gi_[c] : net.i[c]; }
  void map_ends(const Sample& s, const ContactNetwork& net);
  void rebuild(const Sample& s, const ContactNetwork& net);
  void free_matrix();  // K's arrays, now (rebuild and release)
  void compute_offsets(const ContactNetwork& net);
  std::uint64_t version_ = ~std::uint64_t(0);
  int n_particles_ = -1;
  double skin_ = 0.0;
  long rebuilds_ = 0;
};

/// The generic loop over a contact law (the shape of HOOMD-blue's PotentialPair over an evaluator):
/// assembles K and F from law_of(c).respond(input_of(c)) for every contact c (the law's block C and
/// force f, models/contact_law.hpp) and returns the largest force scale of the responses. The loop
/// knows no physics and names no law: it is compiled for the law that law_of returns, inline.
template <class LawOf, class InputOf>
double assemble_law(ContactAssembler& a, const ContactNetwork& net, LawOf&& law_of, InputOf&& input_of,
                    Eigen::VectorXd& F) {
  double scale = 0.0;
  a.assemble(
      net,
      [&](std::size_t c) {
        const auto r = law_of(c).respond(input_of(c));
        scale = std::max(scale, r.scale);
        return ContactBlock{r.C, r.f};
      },
      F);
  return scale;
}

template <class Eval>
void ContactAssembler::assemble(const ContactNetwork& net, Eval&& eval, Eigen::VectorXd& F) {
  std::fill(K_.val.begin(), K_.val.end(), 0.0);
  const int f0 = share_ ? K_.row0 : 0;  // a share: F holds the owned rows only
  F.setZero(share_ ? K_.rows() : K_.n);
  double* v = K_.val.data();
  const bool all = group_.serial();
  const std::size_t count = all ? net.size() : local_.size();
  const bool record = record_op_;
  if (record) op_.begin(3 * op_nodes_, count);
  for (std::size_t q = 0; q < count; ++q) {
    const std::size_t c = all ? q : std::size_t(local_[q]);
    const ContactBlock b = eval(c);
    const Offsets& o = off_[c];
    const int i = end_i(net, c), j = node_j_[c];
    if (record) {
      if (all) op_.set(std::size_t(op_pos_[q]), i, j, b.C);
      else op_.set(std::size_t(op_pos_[q]), op_i_[q], op_j_[q], b.C);
    }
    for (int r = 0; r < 3; ++r)
      for (int s = 0; s < 3; ++s) {
        if (o.ii >= 0) {
          v[o.ii + r * o.si + s] += b.C(r, s);
          if (o.ij >= 0) v[o.ij + r * o.si + s] -= b.C(r, s);
        }
        if (o.jj >= 0) {
          v[o.jj + r * o.sj + s] += b.C(r, s);
          if (o.ji >= 0) v[o.ji + r * o.sj + s] -= b.C(r, s);
        }
      }
    if (o.ii >= 0) F.segment<3>(3 * i - f0) += b.f;
    if (o.jj >= 0) F.segment<3>(3 * j - f0) -= b.f;
  }
}

}  // namespace sinter
