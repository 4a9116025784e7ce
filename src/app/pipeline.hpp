#pragma once
/// The drivers behind the command-line subcommands: each runs stages (app/*_stage.hpp) through one
/// runner (app/runner.hpp) in the case's output folder.
#include <string>

#include "app/burn_out_stage.hpp"
#include "app/packing_stage.hpp"
#include "app/reduction_stage.hpp"
#include "app/run_options.hpp"
#include "app/sintering_stage.hpp"
#include "io/case_file.hpp"

namespace sinter {

/// `sinter run`: packing, sintering to every stop, snapshots, history and log in the output folder.
int run_case(const CaseSettings& cs, const RunOptions& opt);

/// `sinter pack`: writes the green snapshot only.
int pack_case(const CaseSettings& cs, const RunOptions& opt, const std::string& out_file);

/// `sinter sinter`: sinters from a snapshot (green or a stop) to the case's stops.
int sinter_case(const CaseSettings& cs, const RunOptions& opt, const std::string& from);

/// `sinter reduce`: reduces one sintered snapshot as the case's [reduction] table says (docs/physics.md §6);
/// writes OUTPUT/reduction_STEM/ (or --output): history.csv with one row per increment, log.txt,
/// and snapshots with their analyses at the record volume losses.
int reduce_case(const CaseSettings& cs, const RunOptions& opt, const std::string& from);

}  // namespace sinter
