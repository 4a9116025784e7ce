#pragma once
/// A number as an error or warning message shows it: the stream's default (6 significant digits).
#include <sstream>
#include <string>

namespace sinter {

/// v as `std::ostream << v` writes it ("0.5", "1e-06", "2.5e+06").
inline std::string number_text(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

}  // namespace sinter
