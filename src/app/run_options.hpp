#pragma once
/// How a run is asked to go: the command line's options for every subcommand.
#include <string>

#include "app/provenance.hpp"
#include "core/process_group.hpp"
#include "solvers/injected_faults.hpp"

namespace sinter {

/// How a run reports progress.
struct RunOptions {
  bool resume = false;
  bool overwrite = false;  ///< a new run may replace another run's results in its folder (moved aside first)
  bool quiet = false;
  std::string output_override;  ///< replaces the case's output directory if not empty
  bool analyze = true;          ///< analyse every snapshot written (records, tables, analysis.csv)
  bool figures = false;         ///< also draw figures (the command line turns this on)
  FaultInjection fault;         ///< test-only: a numerical fault to trigger (SINTER_INJECT_FAULT)
  double memory_limit = -1.0;   ///< bytes a run may need: < 0 the machine's memory, 0 no check
  /// The processes of a distributed run (mpirun): every rank runs the pipeline, on its share of the
  /// state (docs/method.md "Distributed runs"); rank 0 alone prints and writes the files other than
  /// snapshots.
  ProcessGroup group;
  RunRecord* record = nullptr;  ///< the invocation's origin and warnings, for the logs (none: not recorded)
};

}  // namespace sinter
