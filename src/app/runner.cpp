#include "app/runner.hpp"

#include "core/error.hpp"
#include "io/analysis_record.hpp"
#include "io/snapshot.hpp"

namespace fs = std::filesystem;

namespace sinter {

Runner::Runner(const CaseSettings& cs, const RunOptions& opt, const std::string& folder, FigureJobs* figures,
               RunLog* log)
    : cs_(cs), opt_(opt), out_(folder, opt.group), figures_(figures), log_(log) {}

void Runner::open_log(bool append) {
  own_log_ = std::make_unique<RunLog>(out_, append, opt_.quiet, cs_, opt_.record);
  log_ = own_log_.get();
}

void Runner::clear_snapshots() const {
  if (!out_.writer) return;
  for (const auto& p : out_.snapshots()) fs::remove(p);
}

fs::path Runner::resume(RunState& st, const std::vector<fs::path>& snapshots, const std::string& hash) {
  fs::path last = snapshots.back();
  read_run_state(last.string(), cs_, group(), st);
  // A checkpoint later than the newest snapshot is where the run got to; an unreadable one (a
  // crash cannot leave a partial one: it is renamed into place) is reported and passed over.
  if (fs::exists(out_.checkpoint())) {
    RunState c;
    try {
      read_run_state(out_.checkpoint().string(), cs_, group(), c);
      if (c.meta.stage == snapshot_stage(StageKind::Sintering) && c.s.step > st.s.step) {
        st = std::move(c);
        last = out_.checkpoint();
      }
    } catch (const std::runtime_error& e) {
      say("ignoring the checkpoint " + out_.checkpoint().string() + ": " + e.what());
    }
  }
  SINTER_VERIFY(st.meta.case_hash == hash, InputError,
                "cannot resume from " << last.string() << ": it was written for a different case file (hash "
                                      << st.meta.case_hash << ", case.toml now " << hash << ")");
  say("resuming from " + last.string() + " (" + st.meta.stage + ", step " + std::to_string(st.s.step) + ")" +
      (st.s.share.active ? ", each process reading its part" : ""));
  return last;
}

void Runner::analyze(const fs::path& file, const StateRef& st, const std::string& green) {
  if (!opt_.analyze) return;
  AnalyzeOptions a;
  a.settings = cs_.analysis;
  a.exports = cs_.exports;
  a.figures = opt_.figures;
  a.quiet = true;
  a.jobs = figures_;
  a.green = green;
  a.group = group();  // every rank measures, rank 0 writes
  const std::string table = analyze_state(file.string(), st, a);
  // The series table is kept current at every snapshot; its figure is drawn once, when the run ends.
  if (out_.writer) collect_series((out_.root / "snapshots").string(), (out_.root / "analysis.csv").string());
  if (!table.empty()) note(table);
}

void Runner::draw_series() const {
  if (!opt_.analyze) return;
  AnalyzeOptions a;
  a.exports = cs_.exports;
  a.figures = opt_.figures;
  series_figure((out_.root / "analysis.csv").string(), a);
}

fs::path Runner::write_failed(const StateRef& st) const {
  out_.save_failed(st);
  return out_.failed();
}

void Runner::open_history(HistoryColumns columns, long resume_step) {
  columns_ = std::move(columns);
  history_.reset();
  if (out_.writer)
    history_ = std::make_unique<HistoryWriter>((out_.root / "history.csv").string(), columns_.header(), resume_step);
}

void Runner::history_row() {
  const std::string line = columns_.row();
  if (history_) history_->row(line);
}

CheckpointDue Runner::checkpoint_due(long step) const {
  if (cs_.checkpoint_steps > 0 && step % cs_.checkpoint_steps == 0) return CheckpointDue::BySteps;
  // A checkpoint is written by all ranks together: one whose clock says it is due makes it due for all.
  const bool by_time =
      cs_.checkpoint_minutes > 0 &&
      !group().all_true(std::chrono::duration<double>(std::chrono::steady_clock::now() - last_checkpoint_).count() <
                        60.0 * cs_.checkpoint_minutes);
  return by_time ? CheckpointDue::ByTime : CheckpointDue::No;
}

void Runner::checkpoint(const StateRef& st) {
  out_.save_checkpoint(st);
  restart_checkpoint_clock();
  note(st.meta.label + " -> " + out_.checkpoint().string());
}

void Runner::drop_checkpoint() const {
  std::error_code ec;
  if (out_.writer) fs::remove(out_.checkpoint(), ec);
}

bool shares_state(const CaseSettings& cs, const ProcessGroup& group) {
  return !group.serial() && cs.method != SinteringMethod::Explicit;
}

void read_run_state(const std::string& path, const CaseSettings& cs, const ProcessGroup& group, RunState& st) {
  std::size_t n = 0;
  double time = 0.0;
  std::string stage;
  if (shares_state(cs, group)) read_snapshot_header(path, n, time, &stage);
  if (stage == snapshot_stage(StageKind::Sintering) || stage == snapshot_stage(StageKind::Packing)) {
    read_snapshot_part(path, group, st.s, st.net, st.mats, st.meta);
    if (stage == snapshot_stage(StageKind::Sintering) || group.all_true(st.meta.kept_mean_radius > 0)) return;
  }
  read_snapshot(path, st.s, st.net, st.mats, st.meta);
}

}  // namespace sinter
