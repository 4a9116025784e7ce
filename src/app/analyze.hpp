#pragma once
/// `sinter analyze` and the per-stop analysis of `sinter run`: reads snapshots, measures them,
/// writes records, tables, sections, voxel images and figures next to them.
#include <string>

#include "analysis/microstructure.hpp"
#include "io/analysis_record.hpp"

namespace sinter {

/// Everything an analysis run needs to know.
struct AnalyzeOptions {
  AnalysisSettings settings;
  AnalysisExports exports;
  std::string green;    ///< green snapshot for shrinkage and E11; "" = look for *_green.h5 beside the snapshot
  bool figures = true;  ///< allow figures (exports.figures must be true as well)
  bool quiet = false;
};

/// Analyses one snapshot file; writes STEM.analysis.json, the CSV tables, STEM.section.csv, optionally
/// the voxel image and figures (STEM = the snapshot path without .h5). Returns the printed summary.
std::string analyze_snapshot(const std::string& snapshot, const AnalyzeOptions& opt);

/// Collects the records of a snapshots folder into RUN/analysis.csv and draws the series figure.
void collect_run(const std::string& snapshots_folder, const std::string& csv_path, const AnalyzeOptions& opt);

/// Runs tools/sinter_figures.py with the given arguments; returns false (after a warning on stderr)
/// if python3 or matplotlib is missing or the script fails.
bool run_figure_script(const std::string& args, bool quiet);

}  // namespace sinter
