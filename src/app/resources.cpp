#include "app/resources.hpp"

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "core/error.hpp"
#include "models/materials.hpp"
#include "solvers/backend_registry.hpp"
#include "solvers/green_packing.hpp"

namespace sinter {

MemoryEstimate estimate_memory(const CaseSettings& cs, long particles_packed, long particles_sintered) {
  MemoryEstimate e;
  e.particles_packed = particles_packed;
  e.particles_sintered = particles_sintered;
  std::string model;
  // One step as the backend's memory model has it (BackendEntry::step_bytes). A whole run holds
  // more than one step: packing, the analyses at the stops and, for CHOLMOD, a lagged factor
  // beside a new one. Measured: cases/nio-ysz (10,000) 176 MB against 101 MB for one
  // step; nio-ysz-pf (72,467) 1.84 GB sintering and 2.07 GB reduction against 0.86 GB.
  const double factor = 2.0;
  e.bytes = factor * find_backend(cs.solver.backend).step_bytes(cs.solver, double(particles_sintered), model);
  e.model = "2 x (" + model + ")";
  return e;
}

MemoryEstimate estimate_run_memory(const CaseSettings& cs) {
  long packed = 0, kept = 0;
  const std::vector<std::vector<long>> counts = stack_counts(cs.layers, cs.materials, cs.packing);
  for (std::size_t l = 0; l < cs.layers.size(); ++l)
    for (std::size_t k = 0; k < cs.layers[l].species.size(); ++k) {
      packed += counts[l][k];
      if (cs.materials.items[std::size_t(cs.layers[l].species[k].material)].phase != Phase::Fugitive) kept += counts[l][k];
    }
  return estimate_memory(cs, packed, kept);
}

double available_memory_bytes() {
  double total = 0.0;
  std::ifstream mi("/proc/meminfo");
  for (std::string line; std::getline(mi, line);)
    if (line.rfind("MemTotal:", 0) == 0) {
      std::istringstream in(line.substr(9));
      double kb = 0;
      in >> kb;
      total = kb * 1024.0;
    }
  // cgroup v2 limit of this process's group ("max" = none), then v1.
  for (const char* f : {"/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"}) {
    std::ifstream in(f);
    std::string v;
    if (!(in >> v) || v == "max") continue;
    try {
      const double limit = std::stod(v);
      if (limit > 0 && (total == 0 || limit < total)) total = limit;
    } catch (const std::exception&) {
    }
    break;
  }
  return total;
}

void check_memory(const CaseSettings& cs, const MemoryEstimate& e, double limit_bytes) {
  if (limit_bytes == 0) return;
  const bool machine = limit_bytes < 0;
  const double limit = machine ? available_memory_bytes() : limit_bytes;
  if (limit <= 0 || e.bytes <= limit) return;
  std::ostringstream os;
  os.precision(3);
  os << cs.file << ": this case needs about " << e.bytes / 1e9 << " GB of memory (" << e.particles_sintered
     << " particles";
  if (e.particles_packed != e.particles_sintered) os << " after pore-former removal, " << e.particles_packed << " packed";
  os << "; estimate " << e.model << " for N particles, which measured runs of the reference cases fall within"
     << " -20 % to +40 % of), more than the " << (machine ? "machine's " : "--memory-limit of ") << limit / 1e9
     << " GB; "
     << find_backend(cs.solver.backend).memory_advice
     << "use a smaller sample, or pass --memory-limit 0 to run anyway";
  throw ResourceError(os.str());
}

}  // namespace sinter
