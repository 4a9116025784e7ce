#pragma once
/// Typed errors of the simulator; `main` catches them once and maps them to exit codes.
#include <sstream>
#include <stdexcept>
#include <string>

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
