#include "core/process_group.hpp"

#include <vector>

#include "core/error.hpp"

namespace sinter {

ProcessGroup::ProcessGroup(MPI_Comm comm) : comm_(comm) {
  int init = 0;
  MPI_Initialized(&init);
  SINTER_VERIFY(init, std::logic_error, "ProcessGroup: MPI is not initialized");
  MPI_Comm_rank(comm, &rank_);
  MPI_Comm_size(comm, &size_);
}

NodeRange ProcessGroup::owned_nodes(int n_nodes, int rank) const {
  if (size_ == 1) return {0, n_nodes};
  // The particles (all nodes but the plate) split as evenly as whole numbers allow.
  const long particles = n_nodes > 0 ? n_nodes - 1 : 0;
  auto first = [&](int r) { return int(particles * r / size_); };
  NodeRange range{first(rank), first(rank + 1)};
  if (rank == size_ - 1) range.end = n_nodes;  // the plate
  return range;
}

int ProcessGroup::owner_of_node(int a, int n_nodes) const {
  int lo = 0, hi = size_ - 1;  // the last rank whose range begins at or before a (empty ranges skipped)
  while (lo < hi) {
    const int mid = (lo + hi + 1) / 2;
    if (owned_nodes(n_nodes, mid).begin <= a) lo = mid;
    else hi = mid - 1;
  }
  return lo;
}

double ProcessGroup::reduce(double v, MPI_Op op) const {
  if (size_ == 1) return v;
  double out = v;
  MPI_Allreduce(&v, &out, 1, MPI_DOUBLE, op, comm_);
  return out;
}

void ProcessGroup::barrier() const {
  if (size_ > 1) MPI_Barrier(comm_);
}

double ProcessGroup::max(double v) const { return reduce(v, MPI_MAX); }

double ProcessGroup::min(double v) const { return reduce(v, MPI_MIN); }

long ProcessGroup::exclusive_sum(long v) const {
  if (size_ == 1) return 0;
  long out = 0;
  MPI_Exscan(&v, &out, 1, MPI_LONG, MPI_SUM, comm_);
  return rank_ == 0 ? 0 : out;
}

std::vector<char> ProcessGroup::exchange(const std::vector<std::vector<char>>& send, std::vector<int>* from) const {
  SINTER_VERIFY(int(send.size()) == size_, std::logic_error, "exchange: one buffer per rank expected");
  if (size_ == 1) {
    if (from) *from = {int(send[0].size())};
    return send[0];
  }
  const std::size_t P = std::size_t(size_);
  std::vector<int> scount(P), sdispl(P), rcount(P), rdispl(P);
  std::vector<char> flat;
  for (std::size_t q = 0; q < P; ++q) {
    SINTER_VERIFY(send[q].size() < std::size_t(1) << 30, std::logic_error, "exchange: buffer too large");
    scount[q] = int(send[q].size());
    sdispl[q] = int(flat.size());
    flat.insert(flat.end(), send[q].begin(), send[q].end());
  }
  MPI_Alltoall(scount.data(), 1, MPI_INT, rcount.data(), 1, MPI_INT, comm_);
  long total = 0;
  for (std::size_t q = 0; q < P; ++q) {
    rdispl[q] = int(total);
    total += rcount[q];
  }
  SINTER_VERIFY(total < long(1) << 31, std::logic_error, "exchange: received buffer too large");
  std::vector<char> recv(std::size_t(total) + 1);  // + 1: a valid pointer when nothing comes
  MPI_Alltoallv(flat.data(), scount.data(), sdispl.data(), MPI_BYTE, recv.data(), rcount.data(), rdispl.data(),
                MPI_BYTE, comm_);
  recv.resize(std::size_t(total));
  if (from) *from = rcount;
  return recv;
}

bool ProcessGroup::all_true(bool v) const {
  if (size_ == 1) return v;
  int mine = v ? 1 : 0, all = 0;
  MPI_Allreduce(&mine, &all, 1, MPI_INT, MPI_MIN, comm_);
  return all == 1;
}

double ProcessGroup::sum(double v) const { return reduce(v, MPI_SUM); }

long ProcessGroup::sum(long v) const {
  if (size_ == 1) return v;
  long out = v;
  MPI_Allreduce(&v, &out, 1, MPI_LONG, MPI_SUM, comm_);
  return out;
}

void ProcessGroup::max_at(double& v, long& where) const {
  if (size_ == 1) return;
  // Ties (and NaN, which compares false) go to the lowest rank: gather all and pick in rank order.
  std::vector<double> vs(static_cast<std::size_t>(size_));
  std::vector<long> ws(static_cast<std::size_t>(size_));
  MPI_Allgather(&v, 1, MPI_DOUBLE, vs.data(), 1, MPI_DOUBLE, comm_);
  MPI_Allgather(&where, 1, MPI_LONG, ws.data(), 1, MPI_LONG, comm_);
  std::size_t best = 0;
  for (std::size_t r = 1; r < vs.size(); ++r)
    if (vs[r] > vs[best] || (vs[r] != vs[r] && vs[best] == vs[best])) best = r;  // NaN wins: it fails every check
  v = vs[best];
  where = ws[best];
}

double ProcessGroup::max_abs(const Eigen::VectorXd& v, long offset, long& where) const {
  Eigen::Index k = 0;
  double m = v.size() ? v.cwiseAbs().maxCoeff(&k) : 0.0;
  where = offset + long(k);
  max_at(m, where);
  return m;
}

void ProcessGroup::sum_in_place(std::vector<std::size_t>& v) const {
  if (size_ == 1) return;
  static_assert(sizeof(std::size_t) == sizeof(unsigned long), "size_t is unsigned long here");
  MPI_Allreduce(MPI_IN_PLACE, v.data(), int(v.size()), MPI_UNSIGNED_LONG, MPI_SUM, comm_);
}

void ProcessGroup::sum_in_place(std::vector<long>& v) const {
  if (size_ == 1) return;
  MPI_Allreduce(MPI_IN_PLACE, v.data(), int(v.size()), MPI_LONG, MPI_SUM, comm_);
}

void ProcessGroup::sum_in_place(std::vector<double>& v) const {
  if (size_ == 1) return;
  MPI_Allreduce(MPI_IN_PLACE, v.data(), int(v.size()), MPI_DOUBLE, MPI_SUM, comm_);
}

namespace {
template <class T>
std::vector<T> gather_all(const std::vector<T>& mine, MPI_Datatype type, MPI_Comm comm, int size) {
  const int count = int(mine.size());
  std::vector<int> counts(static_cast<std::size_t>(size)), displs(static_cast<std::size_t>(size), 0);
  MPI_Allgather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, comm);
  for (std::size_t r = 1; r < counts.size(); ++r) displs[r] = displs[r - 1] + counts[r - 1];
  std::vector<T> all(std::size_t(displs.back() + counts.back()));
  MPI_Allgatherv(mine.data(), count, type, all.data(), counts.data(), displs.data(), type, comm);
  return all;
}
}  // namespace

std::vector<std::int64_t> ProcessGroup::all_of(const std::vector<std::int64_t>& mine) const {
  if (size_ == 1) return mine;
  return gather_all(mine, MPI_INT64_T, comm_, size_);
}

std::vector<double> ProcessGroup::all_of(const std::vector<double>& mine) const {
  if (size_ == 1) return mine;
  return gather_all(mine, MPI_DOUBLE, comm_, size_);
}

void ProcessGroup::share_node_segments(Eigen::VectorXd& x, int n_nodes) const {
  if (size_ == 1) return;
  SINTER_VERIFY(x.size() == 3 * Eigen::Index(n_nodes), std::logic_error, "share_node_segments: wrong length");
  std::vector<int> counts(static_cast<std::size_t>(size_)), displs(static_cast<std::size_t>(size_));
  for (int r = 0; r < size_; ++r) {
    const NodeRange g = owned_nodes(n_nodes, r);
    counts[std::size_t(r)] = 3 * g.size();
    displs[std::size_t(r)] = 3 * g.begin;
  }
  MPI_Allgatherv(MPI_IN_PLACE, 0, MPI_DATATYPE_NULL, x.data(), counts.data(), displs.data(), MPI_DOUBLE, comm_);
}

}  // namespace sinter
