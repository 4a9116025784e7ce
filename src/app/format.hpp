#pragma once
/// printf-style formatting of one number for log lines and labels.
#include <cstdio>
#include <string>

namespace sinter {

/// v formatted by the printf format f (one conversion, e.g. "%.4f").
inline std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

}  // namespace sinter
