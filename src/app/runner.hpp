#pragma once
/// The executive of a run: stages advance the state, the runner owns everything that goes to disk
/// for them (snapshots and their analyses, the checkpoint, resume, the history, the log).
#include <chrono>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "app/analyze.hpp"
#include "app/run_folder.hpp"
#include "app/run_options.hpp"
#include "app/stage.hpp"
#include "io/case_file.hpp"
#include "io/history.hpp"

namespace sinter {

/// Why a checkpoint is due after a step.
enum class CheckpointDue { No, ByTime, BySteps };

/// Runs stages in one output folder. Every rank of the run's group holds a runner and calls it
/// alike (its members are collective unless they say otherwise); rank 0 alone writes the files
/// other than snapshots. A reduction of a run's stop gets a runner of its own folder sharing the log.
class Runner {
 public:
  /// Creates `folder` (collective). figures: background figure jobs (nullptr: each figure is drawn
  /// before the run goes on); log: another runner's log to write to (nullptr: open_log makes one).
  Runner(const CaseSettings& cs, const RunOptions& opt, const std::string& folder, FigureJobs* figures,
         RunLog* log = nullptr);
  /// Opens the folder's own log.txt (rank 0), appending to it if `append`.
  void open_log(bool append);
  RunLog& log() { return *log_; }

  const CaseSettings& settings() const { return cs_; }
  const RunOptions& options() const { return opt_; }
  const ProcessGroup& group() const { return opt_.group; }
  const OutputFolder& folder() const { return out_; }
  /// Prints and logs a line (rank 0).
  void say(const std::string& line) { (*log_)(line); }
  /// Logs a line without printing it (rank 0).
  void note(const std::string& line) { log_->note(line); }

  /// Removes a former attempt's snapshot series from the folder (rank 0): a reduction redone on
  /// resume. A new run's folder is cleared by claim_folder (app/folder_claim.hpp) instead.
  void clear_snapshots() const;
  /// Reads the newest state of the folder into st: the last of `snapshots`, or the checkpoint when
  /// it is further on (an unreadable one is reported and passed over); the state must come from the
  /// case file of hash `hash`. Returns the file read.
  std::filesystem::path resume(RunState& st, const std::vector<std::filesystem::path>& snapshots,
                               const std::string& hash);

  /// Writes snapshot `file` of the series (snapshots.xdmf lists it).
  void write(const std::filesystem::path& file, const StateRef& st) const { out_.save(file, st); }
  /// Analyses the state just written to `file` in memory (if the run analyses; its records go beside
  /// the file), logs the summary table and refreshes analysis.csv. green: the green state's file for
  /// shrinkage ("" = the one beside the snapshot).
  void analyze(const std::filesystem::path& file, const StateRef& st, const std::string& green = "");
  /// Draws OUTPUT/series.png from analysis.csv (if the run analyses; waits for it).
  void draw_series() const;
  /// Waits for the figures drawn in the background.
  void wait_figures() const {
    if (figures_) figures_->wait_all();
  }
  /// Writes the last good state after a numerical failure; returns its file.
  std::filesystem::path write_failed(const StateRef& st) const;

  /// Opens history.csv with the header of `columns`; resume_step >= 0 keeps the rows of a former run
  /// up to that step, < 0 starts it anew. The columns' values are read at each history_row().
  void open_history(HistoryColumns columns, long resume_step);
  /// Appends a row: every rank evaluates the columns (their values may be sums over the ranks), rank
  /// 0 writes it.
  void history_row();

  /// Starts the wall clock of checkpoints by time.
  void restart_checkpoint_clock() { last_checkpoint_ = std::chrono::steady_clock::now(); }
  /// Whether a checkpoint is due after `step`: every [sintering] checkpoint_steps steps, or when
  /// checkpoint_minutes passed since the last (on any rank: a checkpoint is written by all together).
  CheckpointDue checkpoint_due(long step) const;
  /// Writes the checkpoint from st (labelled by st.meta.label) and restarts the clock.
  void checkpoint(const StateRef& st);
  /// Removes the checkpoint (rank 0): the stage is done, nothing is left to resume from it.
  void drop_checkpoint() const;

 private:
  const CaseSettings& cs_;
  const RunOptions& opt_;
  OutputFolder out_;
  FigureJobs* figures_;
  std::unique_ptr<RunLog> own_log_;
  RunLog* log_;
  HistoryColumns columns_;
  std::unique_ptr<HistoryWriter> history_;
  std::chrono::steady_clock::time_point last_checkpoint_ = std::chrono::steady_clock::now();
};

/// True when sintering works on each rank's share of the state (several processes, the implicit
/// stepper).
bool shares_state(const CaseSettings& cs, const ProcessGroup& group);

/// Reads a snapshot to sinter from (collective on a group): a state that will be sintered on shares
/// is read by ranges, each rank its owned part (read_snapshot_part), so that no rank holds the
/// whole; a green state without its packing's kept_mean_radius (written before it was stored) and a
/// run on one process read it whole.
void read_run_state(const std::string& path, const CaseSettings& cs, const ProcessGroup& group, RunState& st);

}  // namespace sinter
