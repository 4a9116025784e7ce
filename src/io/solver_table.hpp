#pragma once
/// The case file's [solver] table read through the backend registry: each backend's keys are
/// parsed by its registry row, so a new backend's keys need no change here.
#include "io/toml_reader.hpp"
#include "solvers/solver_options.hpp"

namespace sinter {

/// Reads the [solver] keys of the backends (backend, rtol, max_iterations, blas_threads and every
/// registered backend's own keys; solvers/backend_registry.hpp) from `so` into `opts`. The
/// caller reads the table's other keys and then calls so.check_unknown().
void parse_solver_table(TomlSection& so, SolverOptions& opts);

}  // namespace sinter
