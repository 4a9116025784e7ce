#pragma once
/// Settings of the reduction stage (data only; the [reduction] table of the case file). The
/// algorithm that reads them is in reduction.hpp.
#include <vector>

namespace sinter {

/// Settings of the Newton solve of one increment.
struct NewtonSettings {
  /// Converged when max |residual force| ≤ tolerance · E_min r̄² (E_min: the softest bond modulus,
  /// r̄: mean radius); the displacement error is then about tolerance · r̄.
  double tolerance = 1e-8;
  int max_iterations = 25;       ///< Newton iterations per equilibrium solve before a cut-back
  int max_line_search = 30;      ///< step halvings of the energy line search
};

/// Settings of the reduction stage (the [reduction] table of the case file).
struct ReductionSettings {
  int material = -1;             ///< index of the reducing material (NiO) in the run's MaterialTable
  int product = -1;              ///< material the reduced particles become (Ni), −1 = keep the material
  double volume_loss = 0.41;     ///< target ΔV: relative volume loss of each reducing particle
  int increments = 20;           ///< equal steps of ΔV to the target
  std::vector<double> records;   ///< ΔV at which snapshots are written (always includes the target)
  int max_cutbacks = 10;         ///< successive halvings of a sub-increment before the stage gives up
  int max_rounds = 200;          ///< break/contact rounds per increment
  NewtonSettings newton;
  std::vector<int> from_stops;   ///< `sinter run`: sintering stops (1-based) to reduce from; empty = none
  /// Relative residual of each Newton linear solve (inexact Newton): iterative backends and the
  /// lagged CHOLMOD factor stop there; the Newton tolerance still bounds the force residual.
  double linear_rtol = 1e-2;
  /// Adaptive forcing (Eisenstat & Walker 1996, choice 1): each solve's relative residual follows how
  /// well the last linear model predicted the new residual, between linear_rtol and linear_rtol_max;
  /// false: every solve to linear_rtol.
  bool adaptive_rtol = true;
  double linear_rtol_max = 0.5;
  bool cholmod_lagged = true;    ///< CHOLMOD: reuse a factor as CG preconditioner across Newton iterations
};

}  // namespace sinter
