#pragma once
/// The columns of a reduction's history.csv (one row per increment, row 0 before reduction),
/// declared once.
#include "analysis/microstructure.hpp"
#include "core/sample.hpp"
#include "io/history.hpp"
#include "solvers/reduction.hpp"

namespace sinter {

/// What a reduction history row reads, set by the stage before each row.
struct ReductionFrame {
  int increment = 0;               ///< 0: before reduction
  IncrementRecord rec;             ///< the increment's record
  MicrostructureReport rep;        ///< the state after it
  MicrostructureReport before;     ///< the state before reduction
  double phi = 0.0;                ///< solid fraction of the reducing material (E8's Φ_NiO), 1
  Vec3 shrink = Vec3::Zero();      ///< 1 − σ/σ_before of the centres' spread along z, x, y
  ReductionCounts counts;          ///< the elastic network after it
  double t_analysis = 0.0;         ///< wall time of the measurement, s
};

/// The columns: increment, volume loss, porosity and its E8 estimate, sizes and shrinkages, surface
/// and TPB densities, the network's counts, the Newton figures; values read from `f`.
HistoryColumns reduction_columns(const ReductionFrame& f);

}  // namespace sinter
