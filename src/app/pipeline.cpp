#include "app/pipeline.hpp"

#include <filesystem>

#include "app/folder_claim.hpp"
#include "app/format.hpp"
#include "app/resources.hpp"
#include "app/runner.hpp"
#include "core/error.hpp"
#include "io/snapshot.hpp"

namespace fs = std::filesystem;

namespace sinter {

namespace {
/// The memory estimate of a run from a snapshot of n particles, checked against the limit.
MemoryEstimate checked_estimate(const CaseSettings& cs, const RunOptions& opt, const std::string& snapshot) {
  std::size_t n = 0;
  double time = 0.0;
  read_snapshot_header(snapshot, n, time);
  const MemoryEstimate e = estimate_memory(cs, long(n), long(n));
  check_memory(cs, e, opt.memory_limit);
  return e;
}

std::string describe(const MemoryEstimate& e) {
  return "memory estimate: " + fmt("%.3g", e.bytes / 1e9) + " GB for " + std::to_string(e.particles_sintered) +
         " particles (" + e.model + "), " + fmt("%.3g", available_memory_bytes() / 1e9) + " GB available";
}

std::string output_folder(const CaseSettings& cs, const RunOptions& opt) {
  return opt.output_override.empty() ? cs.output_directory : opt.output_override;
}

/// How a new run may use a folder that holds results: replace them only if asked to.
FolderUse folder_use(const RunOptions& opt) { return opt.overwrite ? FolderUse::Overwrite : FolderUse::Fresh; }

/// Burn-out (of a green state) and sintering through the remaining stops, with the case's stepper.
void sinter_state(const CaseSettings& cs, RunState& st, Runner& runner) {
  std::unique_ptr<SinteringStepper> stepper = make_stepper(cs, runner.group());
  stepper->set_faults(injected_faults(runner.options().fault));
  const bool fresh = st.meta.stage == snapshot_stage(StageKind::Packing);
  const bool share_ready = fresh && st.s.share.active;  // a share of the green state, made whole by burn-out
  if (fresh) BurnOutStage(cs, *stepper).run(st, runner);
  else stepper->set_dt_next(st.meta.dt_next);
  SinteringStage(cs, *stepper, fresh, share_ready).run(st, runner);
}

/// Reduces the sintered state in `from` into the folder `root` (a runner of its own, writing to `log`).
void reduce_snapshot(const CaseSettings& cs, const RunOptions& opt, const fs::path& from, const fs::path& root,
                     RunLog& log, FigureJobs& figures) {
  RunState st;
  read_reduction_start(from, opt.group, st);
  ReductionStage stage(cs, from, st.mats);
  Runner runner(cs, opt, root.string(), &figures, &log);
  stage.run(st, runner);
}
}  // namespace

int run_case(const CaseSettings& cs, const RunOptions& opt) {
  const MemoryEstimate mem = estimate_run_memory(cs);
  check_memory(cs, mem, opt.memory_limit);
  FigureJobs figures;  // stop figures are drawn while sintering goes on
  const FolderLock lock(output_folder(cs, opt), opt.group);
  Runner runner(cs, opt, output_folder(cs, opt), &figures);
  const std::string hash = case_hash(cs.file);
  const auto snaps = runner.folder().snapshots();
  opt.group.barrier();  // every rank has listed the snapshots before rank 0 may move them
  const bool resuming = opt.resume && !snaps.empty();
  // --resume with no snapshot to resume from starts anew over what an earlier attempt left.
  if (!resuming) claim_folder(runner.folder().root, opt.resume ? FolderUse::Overwrite : folder_use(opt), opt.group);
  runner.open_log(resuming);
  runner.say("sinter " + cs.name + ": " + cs.file + (resuming ? " (resume)" : ""));
  runner.note(describe(mem));
  RunState st;
  st.mats = cs.materials;
  if (resuming) {
    runner.resume(st, snaps, hash);
  } else {
    // On several processes sintering on shares, no rank holds the whole packing (pack_stage).
    PackingStage(shares_state(cs, opt.group), runner.folder().snapshot(0, "green"), false).run(st, runner);
    drop_previous_run(runner.folder().root, opt.group);  // the new run has its first complete state
  }
  sinter_state(cs, st, runner);
  if (cs.has_reduction)
    for (int stop : cs.reduction.from_stops)
      reduce_snapshot(cs, opt, runner.folder().snapshot(stop, "stop"),
                      runner.folder().root / ("reduction_stop" + std::to_string(stop)), runner.log(), figures);
  figures.wait_all();
  return 0;
}

int pack_case(const CaseSettings& cs, const RunOptions& opt, const std::string& out_file) {
  const FolderLock lock(output_folder(cs, opt), opt.group);
  Runner runner(cs, opt, output_folder(cs, opt), nullptr);
  claim_folder(runner.folder().root, folder_use(opt), opt.group);
  runner.open_log(false);
  const fs::path file = out_file.empty() ? runner.folder().snapshot(0, "green") : fs::path(out_file);
  RunState st;
  PackingStage(true, file, true).run(st, runner);  // a share on several processes
  drop_previous_run(runner.folder().root, opt.group);
  return 0;
}

int sinter_case(const CaseSettings& cs, const RunOptions& opt, const std::string& from) {
  const MemoryEstimate mem = checked_estimate(cs, opt, from);
  FigureJobs figures;
  const FolderLock lock(output_folder(cs, opt), opt.group);  // it extends the run in that folder
  Runner runner(cs, opt, output_folder(cs, opt), &figures);
  runner.open_log(true);
  runner.note(describe(mem));
  RunState st;
  read_run_state(from, cs, opt.group, st);
  st.meta.case_hash = case_hash(cs.file);
  runner.say("sintering from " + from + " (" + st.meta.stage + ", step " + std::to_string(st.s.step) + ")" +
             (st.s.share.active ? ", each process reading its part" : ""));
  sinter_state(cs, st, runner);
  return 0;
}

int reduce_case(const CaseSettings& cs, const RunOptions& opt, const std::string& from) {
  SINTER_VERIFY(cs.has_reduction, InputError, cs.file << " has no [reduction] table (it says which material reduces)");
  SINTER_VERIFY(fs::is_regular_file(from), InputError, from << ": no such snapshot");
  const MemoryEstimate mem = checked_estimate(cs, opt, from);
  const fs::path root = opt.output_override.empty()
                            ? fs::path(cs.output_directory) / ("reduction_" + fs::path(from).stem().string())
                            : fs::path(opt.output_override);
  FigureJobs figures;
  const FolderLock lock(root, opt.group);
  Runner runner(cs, opt, root.string(), &figures);
  claim_folder(root, folder_use(opt), opt.group);
  runner.open_log(false);
  runner.note(describe(mem));
  reduce_snapshot(cs, opt, from, root, runner.log(), figures);
  drop_previous_run(root, opt.group);
  figures.wait_all();
  return 0;
}

}  // namespace sinter
