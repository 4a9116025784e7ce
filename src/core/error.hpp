#pragma once
/// Typed errors of the simulator; `main` catches them once and maps them to exit codes.
#include <cstdint>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace sinter {

/// Bad user input (case file, command line, snapshot content); exit code 2.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A numerical failure (solver did not converge, NaN, singular system); exit code 3.
class NumericalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A run that would not fit the machine's resources (memory), refused before it starts; exit code 5.
class ResourceError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// What a NumericalFault found wrong.
enum class FaultKind {
  LinearSolve,    ///< the linear solver failed (iterative solve not converged, breakdown)
  Singular,       ///< the system is singular or not positive definite (a mode the null-space handling missed)
  NotFinite,      ///< NaN or infinity in a velocity, position or displacement
  BondRadius,     ///< a bond radius that is negative, vanishing or not finite
  OutsideDomain,  ///< a particle centre left the domain
  Equilibrium,    ///< force equilibrium (sintering) or the Newton iteration (reduction) not reached
};

/// Name of a fault kind as printed in reports ("linear-solve", "singular", ...).
inline const char* fault_name(FaultKind k) {
  switch (k) {
    case FaultKind::LinearSolve: return "linear-solve";
    case FaultKind::Singular: return "singular";
    case FaultKind::NotFinite: return "not-finite";
    case FaultKind::BondRadius: return "bond-radius";
    case FaultKind::OutsideDomain: return "outside-domain";
    case FaultKind::Equilibrium: return "equilibrium";
  }
  return "?";
}

/// A numerical fault located in the state: kind, step (or increment), the global ids of the particles
/// involved and the contact index (-1 if none); the message states the values. Exit code 3.
class NumericalFault : public NumericalError {
 public:
  NumericalFault(FaultKind k, long at_step, std::vector<std::int64_t> ids, long contact_index, const std::string& msg,
                 long dof_index = -1)
      : NumericalError(msg), kind(k), step(at_step), particles(std::move(ids)), contact(contact_index),
        dof(dof_index) {}
  FaultKind kind;
  long step;                              ///< sintering step or reduction increment where it happened (-1: unknown)
  std::vector<std::int64_t> particles;    ///< global particle ids involved (may be empty)
  long contact;                           ///< index of the contact involved, -1 if none
  long dof;                               ///< unknown of the linear system involved (set by solvers), -1 if none
};

/// A file could not be read or written; exit code 4.
class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace sinter

/// Always-on check of a condition that depends on input or numerics; throws `Type` with a streamed message.
#define SINTER_VERIFY(cond, Type, msg)          \
  do {                                          \
    if (!(cond)) {                              \
      std::ostringstream sinter_verify_os_;     \
      sinter_verify_os_ << msg;                 \
      throw Type(sinter_verify_os_.str());      \
    }                                           \
  } while (0)
