#include "solvers/injected_faults.hpp"

#include <limits>

#include "core/error.hpp"
#include "solvers/state_check.hpp"

namespace sinter {

FaultInjection parse_fault_injection(const std::string& spec, const std::string& source) {
  FaultInjection f;
  if (spec.empty()) return f;
  const auto at = spec.find('@');
  const std::string kind = spec.substr(0, at);
  if (kind == "nan-velocity") f.what = FaultInjection::What::NanVelocity;
  else if (kind == "singular") f.what = FaultInjection::What::Singular;
  else if (kind == "negative-bond") f.what = FaultInjection::What::NegativeBond;
  else if (kind == "leave-domain") f.what = FaultInjection::What::LeaveDomain;
  std::size_t used = 0;
  long step = -1;
  if (at != std::string::npos) try {
      step = std::stol(spec.substr(at + 1), &used);
    } catch (const std::exception&) {
      used = 0;
    }
  SINTER_VERIFY(f.what != FaultInjection::What::None && at != std::string::npos && used > 0 &&
                    used == spec.size() - at - 1 && step >= 0,
                InputError,
                source << " = \"" << spec
                       << "\": expected KIND@STEP with KIND nan-velocity, singular, negative-bond or leave-domain");
  f.step = step;
  return f;
}

namespace {
/// Node a's rows and columns of K become zero, and its entries of rhs if given (K may hold some
/// rows only: a share's rhs has those rows).
void zero_node(CsrMatrix& K, int a, Eigen::VectorXd* rhs) {
  for (int q = 0; q < K.rows(); ++q)
    for (int k = K.rowptr[std::size_t(q)]; k < K.rowptr[std::size_t(q) + 1]; ++k)
      if ((K.row0 + q) / 3 == a || K.col[std::size_t(k)] / 3 == a) K.val[std::size_t(k)] = 0.0;
  if (!rhs) return;
  if (rhs->size() == K.rows() && !K.all_rows()) {  // the rows held here only
    if (3 * a >= K.row0 && 3 * a < K.row0 + K.rows()) rhs->segment<3>(3 * a - K.row0).setZero();
  } else {
    rhs->segment<3>(3 * a).setZero();
  }
}

/// The one fault of a FaultInjection, each corruption at its point of the seam.
class InjectedFaults final : public FaultInjector {
 public:
  explicit InjectedFaults(const FaultInjection& f) : f_(f) {}

  void system(long step, const Sample& s, CsrMatrix& K, Eigen::VectorXd* rhs) const override {
    if (!fires(FaultInjection::What::Singular, step)) return;
    const int n = s.share.active ? s.share.n_global : int(s.p.size());  // particles of the whole sample
    zero_node(K, n / 2, rhs);
  }
  void solution(long step, const Sample& s, Eigen::VectorXd& x) const override {
    if (fires(FaultInjection::What::NanVelocity, step))
      x[3 * Eigen::Index(s.p.size() / 2)] = std::numeric_limits<double>::quiet_NaN();
  }
  void centres(long step, std::vector<Vec3>& x, const DomainBounds& d) const override {
    if (fires(FaultInjection::What::LeaveDomain, step) && !x.empty())
      x[x.size() / 2].z() = d.lo.z() - (d.hi.z() - d.lo.z());
  }
  void bond_radii(long step, const ContactNetwork& net, std::vector<double>& a2) const override {
    if (!fires(FaultInjection::What::NegativeBond, step)) return;
    for (std::size_t c = 0; c < net.size(); ++c)  // the first pair contact
      if (net.kind[c] == ContactKind::Pair) {
        a2[c] = -a2[c];
        return;
      }
  }

 private:
  bool fires(FaultInjection::What what, long step) const { return f_.what == what && f_.at(step); }
  FaultInjection f_;
};
}  // namespace

FaultSeam injected_faults(const FaultInjection& f) {
  if (f.what == FaultInjection::What::None) return FaultSeam();
  return FaultSeam(std::make_shared<const InjectedFaults>(f));
}

}  // namespace sinter
