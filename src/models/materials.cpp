#include "models/materials.hpp"

namespace sinter {
const char* phase_name(Phase p) {
  switch (p) {
    case Phase::Electronic: return "electronic";
    case Phase::Ionic: return "ionic";
    case Phase::Fugitive: return "fugitive";
    case Phase::Inert: return "inert";
  }
  return "?";
}
}  // namespace sinter
