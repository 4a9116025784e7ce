#pragma once
/// The columns of a sintering run's history.csv (one row per step), declared once.
#include "analysis/microstructure.hpp"
#include "core/sample.hpp"
#include "io/case_file.hpp"
#include "io/history.hpp"
#include "solvers/step_control.hpp"

namespace sinter {

/// What a sintering history row reads, set by the stage before each row.
struct SinteringFrame {
  const Sample* s = nullptr;    ///< the state after the step
  double tau = 0.0;             ///< normalized-time unit, s
  StepRecord rec;               ///< the step's record (an empty one for the row of the start)
  double coordination = 0.0;    ///< whole-sample mean coordination
  long contacts = 0;            ///< whole-sample contacts
  LayeredPorosity lp;           ///< the porosities measured after the step
  double t_porosity = 0.0;      ///< wall time of that measurement, s
};

/// The columns: step, times, the step's solver figures, the porosities (per layer and the
/// interfaces for a layered case) and the particle-volume porosities; values read from `f`.
HistoryColumns sintering_columns(const CaseSettings& cs, const SinteringFrame& f);

}  // namespace sinter
