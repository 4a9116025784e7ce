#pragma once
/// Memory a run will need, estimated before it starts, and the memory this machine gives it: a case
/// that cannot fit is refused up front with the estimate instead of dying midway.
#include <string>

#include "io/case_file.hpp"

namespace sinter {

/// A run's expected peak memory and what it was computed from.
struct MemoryEstimate {
  long particles_packed = 0;     ///< particles in the packing (pore formers included)
  long particles_sintered = 0;   ///< particles in sintering and reduction (pore formers removed)
  double bytes = 0.0;            ///< expected peak resident memory of the whole run, bytes
  std::string model;             ///< the formula and backend it used, for the message
};

/// Estimate for `particles_sintered` particles: twice one step of the case's backend's memory model
/// (BackendEntry::step_bytes, fitted to the measured peaks in bench/RESULTS.md; docs/method.md
/// "Memory estimate"). particles_packed only enters the report.
MemoryEstimate estimate_memory(const CaseSettings& cs, long particles_packed, long particles_sintered);

/// Estimate for a whole run of the case from its packing (particle counts known before packing).
MemoryEstimate estimate_run_memory(const CaseSettings& cs);

/// Memory this process may use, bytes: the smaller of the machine's memory (MemTotal) and the
/// cgroup limit (memory.max), 0 if neither can be read.
double available_memory_bytes();

/// Throws ResourceError when `e` exceeds `limit_bytes` (< 0: available_memory_bytes(); 0: no
/// check), naming the case, the estimate, its model and the limit.
void check_memory(const CaseSettings& cs, const MemoryEstimate& e, double limit_bytes);

}  // namespace sinter
