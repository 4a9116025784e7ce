#include "app/sintering_stage.hpp"

#include <cmath>

#include "app/format.hpp"
#include "app/progress.hpp"
#include "app/runner.hpp"
#include "core/error.hpp"
#include "parallel/partition.hpp"
#include "solvers/explicit_sintering.hpp"
#include "solvers/quasi_static_sintering.hpp"

namespace sinter {

SinteringLaws make_sintering_laws(const CaseSettings& cs) {
  SinteringLaws law{SinteringLaw(cs.sintering)};
  for (const auto& mp : cs.pair_params) law.set_pair(mp.a, mp.b, mp.p);
  return law;
}

std::unique_ptr<SinteringStepper> make_stepper(const CaseSettings& cs, const ProcessGroup& group) {
  const SinteringLaws law = make_sintering_laws(cs);
  if (cs.method == SinteringMethod::Explicit)
    return std::make_unique<ExplicitSinterer>(law, cs.control, cs.materials, cs.explicit_integrator.mass_scaling,
                                              cs.explicit_integrator.safety, cs.explicit_integrator.damping);
  return std::make_unique<QuasiStaticSinterer>(law, cs.control, make_linear_solver(cs.solver, group), group);
}

SinteringStage::SinteringStage(const CaseSettings& cs, SinteringStepper& stepper, bool fresh, bool share_ready)
    : cs_(cs), stepper_(stepper), fresh_(fresh), share_ready_(share_ready), t_start_(std::chrono::steady_clock::now()) {}

SinteringStage::~SinteringStage() = default;

void SinteringStage::enter(RunState& st, Runner& runner) {
  const ProcessGroup& group = runner.group();
  Sample& s = st.s;
  // On several processes a stepper that splits the state works on each rank's share of it (its own
  // particles, their ghosts and contacts): made here from the owned part each rank read of a
  // sintering snapshot (read_run_state), or from the whole state every rank read (a green snapshot
  // written before kept_mean_radius was stored); burn-out makes a green share's.
  if (stepper_.splits_state() && !group.serial() && !share_ready_) {
    if (!s.share.active) {
      Sample whole = std::move(s);
      ContactNetwork whole_net = std::move(st.net);
      s = Sample{};
      st.net = ContactNetwork{};
      owned_part(whole, whole_net, group, s, st.net);
    }
    complete_share(s, st.net, group, stepper_.ghost_halo(s));
  }
  SINTER_VERIFY(!s.share.active || !group.serial(), std::logic_error, "a share of a state on one process");
  tau_ = cs_.sintering.tau(s.mean_radius());
  st.meta.tau = tau_;
  meter_.set_group(group);  // the porosity of every step: each rank marks a slab of the voxel layers
  margin_ = cs_.analysis.lateral_margin * 2.0 * s.max_radius();
  voxel_ = 2.0 * s.mean_radius() / cs_.analysis.voxels_per_diameter;
  measure_ = porosity_measure(cs_);
  stops_ = sintering_stops(cs_, measure_);
  frame_.s = &s;
  frame_.tau = tau_;
  eps_ = measure(group);
  eps_start_ = eps_;
  runner.open_history(sintering_columns(cs_, frame_), fresh_ ? -1 : s.step);
  if (fresh_) history_row(runner, StepRecord{});
  const long particles_now = whole_particles(s, group), bonds_now = whole_contacts(s, st.net, group);
  runner.say("sintering: " + std::to_string(particles_now) + " particles, " + std::to_string(bonds_now) + " bonds, " +
             stepper_.describe() + ", tau = " + fmt("%.4g", tau_) + " s, " + measure_.name + " " + fmt("%.4f", eps_) +
             ", " + std::to_string(stops_.size() - std::size_t(st.meta.stops_done)) + " stops to go");
  bar_ = std::make_unique<Progress>(runner.options().quiet, cs_.progress_every);
  eps_rate_ = st.meta.eps_rate;
  densest_ = DensestState{eps_, s.step, s.time};
  runner.restart_checkpoint_clock();
}

double SinteringStage::measure(const ProcessGroup& group) {
  const auto t0 = std::chrono::steady_clock::now();
  const Sample& s = st_->s;
  const int n_layers = int(cs_.layers.size());
  LayeredPorosity& lp = frame_.lp;  // last measurement: whole sample, each layer, interfaces
  const Region reg = measuring_region(s, margin_, margin_, group);
  if (n_layers > 1) lp = layered_porosity(s, reg, voxel_, n_layers, margin_, meter_);
  else {
    lp.total = meter_.porosity(s, reg, voxel_);
    lp.total_volumes = particle_volume_porosity(s, reg, {}, group);
  }
  frame_.t_porosity = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return measure_.of(lp);
}

void SinteringStage::history_row(Runner& runner, const StepRecord& rec) {
  const Sample& s = st_->s;
  const ContactNetwork& net = st_->net;
  const ProcessGroup& group = runner.group();
  // The whole sample's counts (summed over the ranks for a share: collective).
  frame_.rec = rec;
  frame_.coordination = mean_coordination(std::size_t(whole_particles(s, group)),
                                          std::size_t(whole_pair_contacts(s, net, group)));
  frame_.contacts = whole_contacts(s, net, group);
  runner.history_row();
}

void SinteringStage::land(RunState& st, Runner& runner, std::size_t k) {
  Sample& s = st.s;
  SnapshotMeta& meta = st.meta;
  bar_->finish();
  meta.stops_done = int(k + 1);
  meta.dt_next = stepper_.dt_next();
  meta.porosity = eps_;
  meta.eps_rate = eps_rate_;
  meta.label = "stop " + std::to_string(k + 1) + " (" + measure_.name + " " + fmt("%.4f", eps_) + ", t/tau " +
               fmt("%.5g", s.time / tau_) + ")";
  const std::filesystem::path file = runner.folder().snapshot(int(k + 1), "stop");
  stepper_.reset_solver_state();     // first: it frees the solver's memory for the write and the analysis
  sort_contacts_globally(s, st.net);  // a share: the contacts in the order a resumed run reads them
  runner.write(file, st.ref());
  const double z = mean_coordination(std::size_t(whole_particles(s, runner.group())),
                                     std::size_t(whole_pair_contacts(s, st.net, runner.group())));
  runner.say(meta.label + ": step " + std::to_string(s.step) + ", time " + fmt("%.5g", s.time) + " s, coordination " +
             fmt("%.3f", z) + " -> " + file.string());
  runner.analyze(file, st.ref());
}

StepRecord SinteringStage::advance(RunState& st, Runner& runner, std::size_t k) {
  SINTER_VERIFY(st.s.step < cs_.max_steps, NumericalError,
                "reached sintering.max_steps = " << cs_.max_steps << " before stop " << k + 1 << " (porosity "
                                                 << eps_ << ")");
  const double cap = stops_[k]->step_cap(view());
  try {
    return stepper_.step(st.s, st.net, cap);
  } catch (const NumericalError& e) {
    bar_->finish();
    runner.say(std::string("numerical failure: ") + e.what());  // the log holds the reason, not only stderr
    st.meta.label = "last good state before a numerical failure";
    st.meta.dt_next = stepper_.dt_next();
    st.meta.porosity = eps_;
    const std::filesystem::path file = runner.write_failed(st.ref());
    runner.say("numerical failure at step " + std::to_string(st.s.step) + "; last good state saved to " +
               file.string());
    throw;
  }
}

void SinteringStage::after_step(RunState& st, Runner& runner, std::size_t k, const StepRecord& rec) {
  const Sample& s = st.s;
  const double eps_new = measure(runner.group());
  if (rec.dt > 0) eps_rate_ = (eps_ - eps_new) / rec.dt;
  eps_ = eps_new;
  if (eps_ < densest_.porosity) densest_ = DensestState{eps_, s.step, s.time};
  if (const std::string why = stops_[k]->unreachable(view(), densest_); !why.empty()) {
    bar_->finish();
    const std::string msg = cs_.file + ": sintering.stops: stop " + std::to_string(k + 1) + " " + why +
                            "; the stops reached so far are written";
    runner.say(msg);
    throw InputError(msg);
  }
  ++steps_here_;
  history_row(runner, rec);
  if (const CheckpointDue due = runner.checkpoint_due(s.step); due != CheckpointDue::No)
    checkpoint(st, runner, due == CheckpointDue::BySteps);
  const StopView start{&s, tau_, eps_start_, 0.0};
  bar_->update(stops_.back()->progress(start, view()), s.step,
               "eps " + fmt("%.4f", eps_) + " t/tau " + fmt("%.4g", s.time / tau_) + " it " +
                   std::to_string(rec.iterations));
  SINTER_VERIFY(std::isfinite(eps_), NumericalError, "porosity is not finite at step " << s.step);
}

void SinteringStage::checkpoint(RunState& st, Runner& runner, bool by_steps) {
  SnapshotMeta m = st.meta;
  m.dt_next = stepper_.dt_next();
  m.porosity = eps_;
  m.eps_rate = eps_rate_;
  m.label = "checkpoint at step " + std::to_string(st.s.step) + " (" + measure_.name + " " + fmt("%.4f", eps_) + ")";
  if (by_steps) {
    stepper_.reset_solver_state();     // first: it frees the solver's memory for the write
    sort_contacts_globally(st.s, st.net);  // a share: the order a resumed run reads (as at stops)
  }
  runner.checkpoint({st.s, st.net, st.mats, m});
}

void SinteringStage::run(RunState& st, Runner& runner) {
  st_ = &st;
  enter(st, runner);
  while (std::size_t(st.meta.stops_done) < stops_.size()) {
    const std::size_t k = std::size_t(st.meta.stops_done);
    if (stops_[k]->reached(view())) {
      land(st, runner, k);
      continue;
    }
    const StepRecord rec = advance(st, runner, k);
    after_step(st, runner, k, rec);
  }
  bar_->finish();
  runner.drop_checkpoint();  // every stop is written: nothing left to resume from it
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start_).count();
  runner.say("sintering done: " + std::to_string(steps_here_) + " steps in " + fmt("%.2f", wall) + " s, final " +
             measure_.name + " " + fmt("%.4f", eps_));
  if (const std::string sum = stepper_.solver_summary(); !sum.empty()) runner.say(sum);
  runner.draw_series();
  runner.wait_figures();
  st_ = nullptr;
}

}  // namespace sinter
