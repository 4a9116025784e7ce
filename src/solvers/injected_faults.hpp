#pragma once
/// The test implementation of the fault seam (solvers/fault_seam.hpp): one deliberate fault, named
/// by KIND@STEP (the environment variable SINTER_INJECT_FAULT of the command line, or a test), and
/// the corruption of the state that triggers it. For the tests of the fault reports only.
#include <string>

#include "solvers/fault_seam.hpp"

namespace sinter {

/// A deliberate fault: what goes wrong and at which step (sintering: the number of the step being
/// computed, from 1; reduction: the increment, i.e. the call of Reducer::advance_to, from 1).
struct FaultInjection {
  enum class What { None, NanVelocity, Singular, NegativeBond, LeaveDomain };
  What what = What::None;
  long step = -1;
  bool at(long st) const { return what != What::None && st == step; }
};

/// Parses "KIND@STEP" with KIND nan-velocity | singular | negative-bond | leave-domain; empty = none.
/// Throws InputError naming `source` (e.g. the environment variable) for anything else.
FaultInjection parse_fault_injection(const std::string& spec, const std::string& source);

/// The seam that triggers fault f at its step (What::None: an unarmed seam). At that step:
/// - Singular: the rows and columns of K of the middle particle of the whole sample (node N/2)
///   become zero, and its entries of the right-hand side, so that nothing holds it;
/// - NanVelocity: the x entry of the solution of the middle particle held here (index n/2) is NaN;
/// - LeaveDomain: the centre of that particle moves one domain height below the domain;
/// - NegativeBond: the squared bond radius of the first pair contact changes sign.
FaultSeam injected_faults(const FaultInjection& f);

}  // namespace sinter
