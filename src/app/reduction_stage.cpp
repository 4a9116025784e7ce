#include "app/reduction_stage.hpp"

#include <algorithm>
#include <cmath>

#include "app/analyze.hpp"
#include "app/format.hpp"
#include "app/progress.hpp"
#include "app/runner.hpp"
#include "core/error.hpp"
#include "io/snapshot.hpp"
#include "parallel/partition.hpp"
#include "solvers/backend_registry.hpp"

namespace fs = std::filesystem;

namespace sinter {

namespace {
/// The materials of a snapshot with the case's elastic properties (matched by name), plus the
/// reduction product if the snapshot lacks it; returns the reducing and product indices in it.
MaterialTable reduction_materials(const CaseSettings& cs, const MaterialTable& snap, int& reducing, int& product) {
  MaterialTable m = snap;
  for (auto& mat : m.items) {
    const int k = cs.materials.find(mat.name);
    SINTER_VERIFY(k >= 0, InputError,
                  "the snapshot's material \"" << mat.name << "\" is not declared in " << cs.file << " [[materials]]");
    mat.elastic = cs.materials.items[std::size_t(k)].elastic;
  }
  const std::string& rname = cs.materials.items[std::size_t(cs.reduction.material)].name;
  reducing = m.find(rname);
  SINTER_VERIFY(reducing >= 0, InputError, "reduction.material \"" << rname << "\" is not in the snapshot");
  product = -1;
  if (cs.reduction.product >= 0) {
    const Material& p = cs.materials.items[std::size_t(cs.reduction.product)];
    product = m.find(p.name);
    if (product < 0) {
      m.items.push_back(p);
      product = int(m.size() - 1);
    }
  }
  return m;
}

/// The volume losses of the increments: equal steps to the target, plus the record points.
std::vector<double> increment_targets(const ReductionSettings& set) {
  std::vector<double> targets;
  for (int k = 1; k <= set.increments; ++k) targets.push_back(set.volume_loss * k / set.increments);
  for (double r : set.records) targets.push_back(r);
  std::sort(targets.begin(), targets.end());
  targets.erase(std::unique(targets.begin(), targets.end(), [](double a, double b) { return std::abs(a - b) < 1e-12; }),
                targets.end());
  return targets;
}
}  // namespace

void read_reduction_start(const fs::path& from, const ProcessGroup& group, RunState& st) {
  // On several processes each rank reads its part of the sintered state and reduces its share of it
  // (Reducer: its own particles, their ghosts and contacts); no rank holds the whole.
  std::string stage;
  {
    std::size_t n = 0;
    double time = 0.0;
    read_snapshot_header(from.string(), n, time, &stage);
  }
  SINTER_VERIFY(stage == snapshot_stage(StageKind::Sintering), InputError,
                "reduction starts from a sintered state; " << from.string() << " is a " << stage << " snapshot");
  if (group.serial()) {
    read_snapshot(from.string(), st.s, st.net, st.mats, st.meta);
  } else {
    read_snapshot_part(from.string(), group, st.s, st.net, st.mats, st.meta);
    complete_share(st.s, st.net, group, Reducer::ghost_halo(st.s));
  }
}

ReductionStage::ReductionStage(const CaseSettings& cs, const fs::path& from, const MaterialTable& snapshot_materials)
    : cs_(cs), source_(from.filename().string()), green_(find_green(from.string())),
      t_start_(std::chrono::steady_clock::now()) {
  mats_ = reduction_materials(cs, snapshot_materials, reducing_, product_);
}

ReductionStage::~ReductionStage() = default;

Sample ReductionStage::view() const {
  // The state as the analysis and the snapshots see it: the product material for reduced particles.
  Sample v = red_->sample();
  if (product_ >= 0 && red_->volume_loss() > 0)
    for (auto& m : v.p.material)
      if (m == reducing_) m = product_;
  return v;
}

Vec3 ReductionStage::spread() const {
  // Sample size by second moments of the centres (σ_z, σ_x, σ_y): robust against surface roughness
  // and exact for a homogeneous shrinkage; shrink = 1 − σ/σ_before.
  const Sample& r = red_->sample();
  const std::size_t own = std::size_t(owned_count(r));
  std::vector<double> m{0.0, 0.0, 0.0, double(own)}, q{0.0, 0.0, 0.0};
  for (std::size_t k = 0; k < own; ++k)
    for (int d = 0; d < 3; ++d) m[std::size_t(d)] += r.p.x[k][d];
  over_.sum_in_place(m);
  const Vec3 mean = Vec3(m[0], m[1], m[2]) / m[3];
  for (std::size_t k = 0; k < own; ++k)
    for (int d = 0; d < 3; ++d) q[std::size_t(d)] += (r.p.x[k][d] - mean[d]) * (r.p.x[k][d] - mean[d]);
  over_.sum_in_place(q);
  return Vec3((Vec3(q[0], q[1], q[2]) / m[3]).cwiseSqrt());
}

MicrostructureReport ReductionStage::measure(Runner& runner, double& seconds) const {
  const auto t0 = std::chrono::steady_clock::now();
  const Sample v = view();
  MicrostructureReport rep = analyze_microstructure(v, red_->network(), mats_, cs_.analysis, nullptr, runner.group());
  seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return rep;
}

void ReductionStage::history_row(Runner& runner, int increment, const IncrementRecord& rec,
                                 const MicrostructureReport& rep, double t_analysis) {
  frame_.increment = increment;
  frame_.rec = rec;
  frame_.rep = rep;
  frame_.t_analysis = t_analysis;
  frame_.counts = red_->counts();
  frame_.shrink = Vec3(Vec3::Ones() - spread().cwiseQuotient(spread0_));
  runner.history_row();
}

void ReductionStage::enter(RunState& st, Runner& runner) {
  const ProcessGroup& group = runner.group();
  set_ = cs_.reduction;
  set_.material = reducing_;
  runner.clear_snapshots();
  // Inexact Newton: each linear solve to linear_rtol; a backend that factorizes reuses a factor as
  // the CG preconditioner while it converges fast (the same result with fewer factorizations).
  SolverOptions so = cs_.solver;
  so.rtol = set_.linear_rtol;
  set_factor_reuse(so, set_.cholmod_lagged);
  so.cholmod_drop_zero_blocks = true;  // broken bonds and near pairs are zero blocks of the pattern
  // Split over the ranks like the sintering.
  red_ = std::make_unique<Reducer>(st.s, st.net, mats_, set_, make_linear_solver(so, group), group);
  red_->set_faults(injected_faults(runner.options().fault));
  column_ = 2.0 * st.s.mean_radius();
  bottom0_ = column_bottom_height(red_->sample(), {}, column_, group);
  over_ = share_group(st.s, group);
  // Solid fraction of the reducing material (E8's Φ_NiO): its share of the particle volume.
  std::vector<double> vol{0.0, 0.0};  // reducing, all
  for (std::size_t k = 0; k < std::size_t(owned_count(st.s)); ++k) {
    if (mats_.items[std::size_t(st.s.p.material[k])].phase == Phase::Fugitive) continue;
    const double v = st.s.p.radius[k] * st.s.p.radius[k] * st.s.p.radius[k];
    vol[1] += v;
    if (st.s.p.material[k] == reducing_) vol[0] += v;
  }
  over_.sum_in_place(vol);
  frame_.phi = vol[1] > 0 ? vol[0] / vol[1] : 0.0;
  runner.open_history(reduction_columns(frame_), -1);
  runner.say("reduction of " + source_ + ": " + std::to_string(whole_particles(st.s, group)) + " particles, " +
             std::to_string(whole_contacts(st.s, st.net, group)) + " bonds, " +
             cs_.materials.items[std::size_t(cs_.reduction.material)].name + " fraction " + fmt("%.3f", frame_.phi) +
             ", to volume loss " + fmt("%.3f", set_.volume_loss) + " in " + std::to_string(set_.increments) +
             " increments, " + red_->solver().name());
  spread0_ = spread();
  double t_an = 0.0;
  frame_.before = measure(runner, t_an);
  history_row(runner, 0, IncrementRecord{}, frame_.before, t_an);
  bar_ = std::make_unique<Progress>(runner.options().quiet, 1);
}

IncrementRecord ReductionStage::advance(const RunState& st, Runner& runner, double target) {
  try {
    return red_->advance_to(target);
  } catch (const NumericalError& e) {
    bar_->finish();
    runner.say(std::string("numerical failure: ") + e.what());
    SnapshotMeta fm = st.meta;
    fm.stage = snapshot_stage(StageKind::Reduction);
    fm.label = "last equilibrium before a numerical failure (volume loss " + fmt("%.4f", red_->volume_loss()) + ")";
    const Sample v = view();
    const fs::path file = runner.write_failed({v, red_->network(), mats_, fm});
    runner.say("reduction failed after volume loss " + fmt("%.4f", red_->volume_loss()) +
               "; last equilibrium saved to " + file.string());
    throw;
  }
}

void ReductionStage::record(const RunState& st, Runner& runner, const IncrementRecord& rec,
                            const MicrostructureReport& rep) {
  const Sample v = view();
  const ContactNetwork net = red_->network();
  SnapshotMeta rm = st.meta;
  rm.stage = snapshot_stage(StageKind::Reduction);
  rm.porosity = rep.porosity;
  rm.label = "reduced to volume loss " + fmt("%.3f", rec.volume_loss) + " from " + source_;
  const fs::path file = runner.folder().snapshot(++index_, "dv" + fmt("%.3f", rec.volume_loss));
  runner.write(file, {v, net, mats_, rm});
  bar_->finish();
  const Vec3 sh = Vec3(Vec3::Ones() - spread().cwiseQuotient(spread0_));
  runner.say(rm.label + ": porosity " + fmt("%.4f", rep.porosity) + " (E8 " +
             fmt("%.4f", e8_porosity(frame_.before.porosity, rec.volume_loss, frame_.phi)) + "), shrinkage z " +
             fmt("%.4f", sh.z()) + " x " + fmt("%.4f", sh.x()) + ", TPB " + fmt("%.4g", rep.tpb_total) + " m^-2 -> " +
             file.string());
  runner.analyze(file, {v, net, mats_, rm}, green_);
}

void ReductionStage::finish(RunState& st, Runner& runner, std::size_t increments) {
  bar_->finish();
  const ReductionCounts c = red_->counts();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start_).count();
  runner.say("reduction done: " + std::to_string(increments) + " increments, " + std::to_string(newton_) +
             " Newton iterations, " + std::to_string(factorizations_) + " factorizations, " +
             std::to_string(c.bonds_broken) + " bonds lost, " + std::to_string(c.contacts) + " contacts gained, " +
             std::to_string(c.loose) + " loose particles, " + std::to_string(c.detached_clusters) +
             " detached clusters, " + fmt("%.2f", wall) + " s");
  if (const std::string sum = red_->solver().summary(); !sum.empty()) runner.say(sum);
  if (st.s.share.active)
    runner.say("distributed state: each process reduced its share, " + std::to_string(red_->ghost_refreshes()) +
               " ghost fetches after the first");
  st.s = view();
  st.net = red_->network();
  st.mats = mats_;
  st.meta.stage = snapshot_stage(StageKind::Reduction);
}

void ReductionStage::run(RunState& st, Runner& runner) {
  enter(st, runner);
  const std::vector<double> targets = increment_targets(set_);
  std::size_t next_record = 0;
  for (std::size_t k = 0; k < targets.size(); ++k) {
    const IncrementRecord rec = advance(st, runner, targets[k]);
    // Keep the bottom surface where it was: the sample shrinks about its middle, not about z = 0.
    red_->translate(Vec3(0, 0, bottom0_ - column_bottom_height(red_->sample(), {}, column_, runner.group())));
    newton_ += rec.newton_iterations;
    factorizations_ += rec.factorizations;
    double t_an = 0.0;
    const MicrostructureReport rep = measure(runner, t_an);
    history_row(runner, int(k + 1), rec, rep, t_an);
    bar_->update(double(k + 1) / double(targets.size()), long(k + 1),
                 "dV " + fmt("%.3f", rec.volume_loss) + " eps " + fmt("%.4f", rep.porosity) + " newton " +
                     std::to_string(rec.newton_iterations));
    if (next_record < set_.records.size() && std::abs(targets[k] - set_.records[next_record]) < 1e-12) {
      ++next_record;
      record(st, runner, rec, rep);
    }
  }
  finish(st, runner, targets.size());
}

}  // namespace sinter
