#pragma once
/// `sinter analyze` and the per-stop analysis of `sinter run`: reads snapshots, measures them,
/// writes records, tables, sections, voxel images and figures next to them.
#include <string>
#include <sys/types.h>
#include <utility>
#include <vector>

#include "analysis/microstructure.hpp"
#include "app/stage.hpp"
#include "io/analysis_record.hpp"

namespace sinter {

/// Figure drawing in child processes, so a run does not wait for python: start() returns at once,
/// a job with the same key is awaited before its successor starts (it writes the same files), and
/// wait_all() (also called by the destructor) reaps every job and warns about failed ones.
class FigureJobs {
 public:
  FigureJobs() = default;
  FigureJobs(const FigureJobs&) = delete;
  FigureJobs& operator=(const FigureJobs&) = delete;
  ~FigureJobs() { wait_all(); }
  /// Starts tools/sinter_figures.py with args; false if the script cannot be found or started.
  bool start(const std::string& args, const std::string& key);
  /// Waits for every job; returns false if any failed.
  bool wait_all();

 private:
  std::vector<std::pair<pid_t, std::string>> jobs_;  // pid, key
  void wait_for(std::size_t k, bool& ok);
};

/// Everything an analysis run needs to know.
struct AnalyzeOptions {
  AnalysisSettings settings;
  AnalysisExports exports;
  std::string green;    ///< green snapshot for shrinkage and E11; "" = look for *_green.h5 beside the snapshot
  bool figures = true;  ///< allow figures (exports.figures must be true as well)
  bool quiet = false;
  FigureJobs* jobs = nullptr;  ///< draw figures in the background through these; nullptr = wait for them
  ProcessGroup group;          ///< processes that share the measuring (each reads the snapshot; rank 0 writes)
};

/// The green snapshot beside `snapshot` (the first *_green.h5 in its folder), or "".
std::string find_green(const std::string& snapshot);

/// Analyses one snapshot file; writes STEM.analysis.json, the CSV tables, STEM.section.csv, optionally
/// the voxel image and figures (STEM = the snapshot path without .h5). Returns the printed summary.
/// Collective on opt.group: the metrics are measured by all its processes, the files written by
/// rank 0 alone (the section and the voxel image are rank 0's work).
std::string analyze_snapshot(const std::string& snapshot, const AnalyzeOptions& opt);

/// Analyses a state held in memory as the snapshot file `snapshot` it was just written to, without
/// reading that back: the same records, tables and figures beside it as analyze_snapshot(snapshot).
/// Collective like analyze_snapshot; a share (Sample::share) is measured as analyze_snapshot
/// measures the file's: on each rank's owned particles with the analysis' own ghosts.
std::string analyze_state(const std::string& snapshot, const StateRef& st, const AnalyzeOptions& opt);

/// Collects the records of a snapshots folder into RUN/analysis.csv and draws the series figure.
void collect_run(const std::string& snapshots_folder, const std::string& csv_path, const AnalyzeOptions& opt);

/// Draws RUN/series.png from analysis.csv at csv_path (if opt allows figures), waiting for it.
void series_figure(const std::string& csv_path, const AnalyzeOptions& opt);

/// Runs tools/sinter_figures.py with the given arguments; returns false (after a warning on stderr)
/// if python3 or matplotlib is missing or the script fails.
bool run_figure_script(const std::string& args, bool quiet);

}  // namespace sinter
