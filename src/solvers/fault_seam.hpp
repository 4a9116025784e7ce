#pragma once
/// The test seam for numerical faults: the few named points of a sintering step or a reduction
/// increment where a test may corrupt the state on purpose, so that the fault reports (state
/// checks, located solver faults, the last good state) can be tested. The physics code calls each
/// point in one line; the corruptions themselves are in solvers/injected_faults.cpp.
#include <Eigen/Core>
#include <memory>
#include <utility>
#include <vector>

#include "assembly/block_system.hpp"
#include "assembly/contact_network.hpp"
#include "core/sample.hpp"

namespace sinter {

struct DomainBounds;

/// What a test plugs into the seam: one member per named point, each called with the number of the
/// step being computed (sintering: from 1; reduction: the increment, from 1) and the state there.
class FaultInjector {
 public:
  virtual ~FaultInjector() = default;
  /// The assembled, pinned system K of sample s (node per particle, the plate last) and its
  /// right-hand side rhs (null: none), before the backend solves it.
  virtual void system(long step, const Sample& s, CsrMatrix& K, Eigen::VectorXd* rhs) const = 0;
  /// The solution of that system, 3 entries per particle of s then the plate: velocities (m/s) in
  /// sintering, the Newton displacement (m) in reduction; before the finite check.
  virtual void solution(long step, const Sample& s, Eigen::VectorXd& x) const = 0;
  /// The moved particle centres x (m), before the check that they stay in `domain`.
  virtual void centres(long step, std::vector<Vec3>& x, const DomainBounds& domain) const = 0;
  /// The new squared bond radii a2 (m²) of the contacts of net, before their check.
  virtual void bond_radii(long step, const ContactNetwork& net, std::vector<double>& a2) const = 0;
};

/// What a stepper holds and calls at the named points. Default-constructed it holds no injector and
/// every point is an inline test of one pointer: a run without a test fault does nothing more.
class FaultSeam {
 public:
  FaultSeam() = default;
  explicit FaultSeam(std::shared_ptr<const FaultInjector> injector) : injector_(std::move(injector)) {}
  /// True when an injector is plugged in.
  bool armed() const { return injector_ != nullptr; }

  void system(long step, const Sample& s, CsrMatrix& K, Eigen::VectorXd* rhs) const {
    if (injector_) injector_->system(step, s, K, rhs);
  }
  void solution(long step, const Sample& s, Eigen::VectorXd& x) const {
    if (injector_) injector_->solution(step, s, x);
  }
  void centres(long step, std::vector<Vec3>& x, const DomainBounds& domain) const {
    if (injector_) injector_->centres(step, x, domain);
  }
  void bond_radii(long step, const ContactNetwork& net, std::vector<double>& a2) const {
    if (injector_) injector_->bond_radii(step, net, a2);
  }

 private:
  std::shared_ptr<const FaultInjector> injector_;
};

}  // namespace sinter
