#pragma once
/// The processes a run is spread over (an MPI communicator), and the split of the system's nodes
/// among them. A serial group makes no MPI call, so a serial run never needs MPI initialized.
#include <mpi.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <exception>
#include <vector>

namespace sinter {

/// A contiguous range [begin, end) of node indices (particles 0..N−1, then the plate node N).
struct NodeRange {
  int begin = 0;
  int end = 0;
  int size() const { return end - begin; }
  bool contains(int a) const { return a >= begin && a < end; }
};

/// Appends the bytes of v to a message buffer (ProcessGroup::exchange).
template <class T>
void put_bytes(std::vector<char>& b, const T& v) {
  const std::size_t at = b.size();
  b.resize(at + sizeof v);
  std::memcpy(b.data() + at, &v, sizeof v);
}
/// Reads a T from a message buffer at `at`, and moves `at` past it.
template <class T>
T get_bytes(const std::vector<char>& b, std::size_t& at) {
  T v;
  std::memcpy(&v, b.data() + at, sizeof v);
  at += sizeof v;
  return v;
}

class ProcessGroup;

/// Runs f() on every process of the group (collective) so that they fail together: when it throws
/// an E on some process, every process throws, that one its own exception and the others what
/// elsewhere() throws; so that none waits in a later collective call. On one process it calls f().
template <class E, class F, class Elsewhere>
void fail_together(const ProcessGroup& group, F&& f, Elsewhere&& elsewhere);

/// The processes of a run and this one's rank in them; the reductions the solver layer needs.
class ProcessGroup {
 public:
  /// One process, no MPI.
  ProcessGroup() = default;
  /// The processes of comm (MPI must be initialized); a communicator of size 1 behaves as serial.
  explicit ProcessGroup(MPI_Comm comm);
  int rank() const { return rank_; }
  int size() const { return size_; }
  bool serial() const { return size_ == 1; }
  /// The communicator (MPI_COMM_SELF for a serial group; valid only once MPI is initialized).
  MPI_Comm comm() const { return comm_; }

  /// The nodes this process owns of n_nodes (the last is the plate): ranks own consecutive ranges
  /// of near-equal size in index order (spatial order, see spatial_order); the plate goes with the
  /// last rank. A rank may own none when there are fewer nodes than ranks.
  NodeRange owned_nodes(int n_nodes) const { return owned_nodes(n_nodes, rank_); }
  NodeRange owned_nodes(int n_nodes, int rank) const;
  /// The rank whose owned_nodes(n_nodes) holds node a (0 <= a < n_nodes).
  int owner_of_node(int a, int n_nodes) const;

  /// True on the process that writes a run's files (rank 0).
  bool writer() const { return rank_ == 0; }
  /// Waits for every process (files one rank wrote are then there for the others to read).
  void barrier() const;
  /// Largest value over the processes.
  double max(double v) const;
  /// Smallest value over the processes.
  double min(double v) const;
  /// The sum of v over the ranks below this one (0 on rank 0).
  long exclusive_sum(long v) const;
  /// Personalized all-to-all of bytes: send[q] goes to rank q; returns what every rank sent here,
  /// concatenated in rank order, with from[q] the bytes that came from rank q (collective).
  std::vector<char> exchange(const std::vector<std::vector<char>>& send, std::vector<int>* from = nullptr) const;
  /// True on every process if v is true on every process.
  bool all_true(bool v) const;
  /// Sum over the processes.
  double sum(double v) const;
  long sum(long v) const;
  /// Largest value over the processes and the `where` that comes with it (the lowest rank's on a tie).
  void max_at(double& v, long& where) const;
  /// Largest |v_k| over the processes (0 for empty parts), and in `where` its k + offset on the
  /// process that holds it (offset: the global index of this process's v_0).
  double max_abs(const Eigen::VectorXd& v, long offset, long& where) const;
  /// 2-norm of a vector split over the processes (each holds a part; entries held twice count twice).
  template <class Derived>
  double norm(const Eigen::MatrixBase<Derived>& v) const {
    return std::sqrt(sum(double(v.squaredNorm())));
  }
  /// Sums v element by element over the processes (exact: integers), in place.
  void sum_in_place(std::vector<std::size_t>& v) const;
  void sum_in_place(std::vector<long>& v) const;
  /// Sums v element by element over the processes, in place (a rounding error apart from one sum).
  void sum_in_place(std::vector<double>& v) const;
  /// The particles [begin, end) of n this process owns: owned_nodes(n + 1) without the plate node.
  NodeRange owned_particles(int n) const {
    NodeRange r = owned_nodes(n + 1);
    r.end = std::min(r.end, n);
    return r;
  }
  /// The values of every process, in rank order (on every process).
  std::vector<std::int64_t> all_of(const std::vector<std::int64_t>& mine) const;
  std::vector<double> all_of(const std::vector<double>& mine) const;
  /// Each process holds the entries [3·range.begin, 3·range.end) of x (its owned nodes, 3 per node);
  /// afterwards every process holds all of x. x has 3 entries per node on every process.
  void share_node_segments(Eigen::VectorXd& x, int n_nodes) const;

 private:
  double reduce(double v, MPI_Op op) const;  // allreduce of one double (v itself on one process)
  MPI_Comm comm_ = MPI_COMM_SELF;
  int rank_ = 0;
  int size_ = 1;
};

template <class E, class F, class Elsewhere>
void fail_together(const ProcessGroup& group, F&& f, Elsewhere&& elsewhere) {
  if (group.serial()) return f();
  std::exception_ptr failure;
  try {
    f();
  } catch (const E&) {
    failure = std::current_exception();
  }
  if (group.all_true(!failure)) return;
  if (failure) std::rethrow_exception(failure);
  elsewhere();
}

}  // namespace sinter
