#pragma once
/// Preconditioned conjugate gradients on a CsrMatrix with a callable preconditioner.
#include <Eigen/Core>
#include <cmath>

#include "assembly/block_system.hpp"

namespace sinter {

/// Result of pcg(): iterations and final relative residual.
struct PcgResult {
  int iterations = 0;
  double residual = 0.0;
  bool converged = false;
};

/// Solves K x = b to ||b - K x|| <= rtol ||b||; precond(r, z) computes z = M^-1 r.
template <class Precond>
PcgResult pcg(const CsrMatrix& K, const Eigen::VectorXd& b, Eigen::VectorXd& x, Precond&& precond,
              double rtol, int max_it) {
  PcgResult res;
  const double bn = b.norm();
  if (bn == 0.0) {
    x.setZero(b.size());
    res.converged = true;
    return res;
  }
  if (x.size() != b.size()) x.setZero(b.size());
  Eigen::VectorXd r(b.size()), z(b.size()), p(b.size()), q(b.size());
  K.multiply(x, q);
  r = b - q;
  res.residual = r.norm() / bn;
  if (res.residual <= rtol) {
    res.converged = true;
    return res;
  }
  precond(r, z);
  p = z;
  double rz = r.dot(z);
  for (int it = 1; it <= max_it; ++it) {
    K.multiply(p, q);
    const double alpha = rz / p.dot(q);
    x += alpha * p;
    r -= alpha * q;
    res.iterations = it;
    res.residual = r.norm() / bn;
    if (res.residual <= rtol) {
      res.converged = true;
      return res;
    }
    precond(r, z);
    const double rz_new = r.dot(z);
    p = z + (rz_new / rz) * p;
    rz = rz_new;
  }
  return res;
}

}  // namespace sinter
