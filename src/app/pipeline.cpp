#include "app/pipeline.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "analysis/microstructure.hpp"
#include "analysis/porosity.hpp"
#include "app/analyze.hpp"
#include "app/progress.hpp"
#include "app/resources.hpp"
#include "core/error.hpp"
#include "io/history.hpp"
#include "io/snapshot.hpp"
#include "parallel/partition.hpp"
#include "solvers/backend_registry.hpp"
#include "solvers/explicit_sintering.hpp"
#include "solvers/quasi_static_sintering.hpp"
#include "solvers/reduction.hpp"

namespace fs = std::filesystem;

namespace sinter {

namespace {

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

/// Output folder of a run: log, history, snapshots. In a distributed run rank 0 alone writes
/// (`writer`); the others only read what it wrote before a barrier.
struct OutputFolder {
  fs::path root;
  ProcessGroup group;
  bool writer = true;
  OutputFolder(const std::string& dir, const ProcessGroup& g) : root(dir), group(g), writer(g.writer()) {
    if (writer) create();
    group.barrier();
  }
  void create() const {
    std::error_code ec;
    fs::create_directories(root / "snapshots", ec);
    SINTER_VERIFY(!ec, IoError, "cannot create output folder " << (root / "snapshots").string() << ": " << ec.message());
    const fs::path probe = root / ".write_test";
    std::FILE* f = std::fopen(probe.c_str(), "w");
    SINTER_VERIFY(f, IoError, "output folder " << root.string() << " is not writable");
    std::fclose(f);
    fs::remove(probe, ec);
  }
  /// The sintering checkpoint (one file, replaced atomically; not part of the snapshot series).
  fs::path checkpoint() const { return root / "checkpoint.h5"; }
  fs::path snapshot(int index, const std::string& what) const {
    char b[32];
    std::snprintf(b, sizeof b, "%03d_", index);
    return root / "snapshots" / (std::string(b) + what + ".h5");
  }
  /// Snapshots in order of their index prefix.
  std::vector<fs::path> snapshots() const {
    std::vector<fs::path> v;
    for (const auto& e : fs::directory_iterator(root / "snapshots"))
      if (is_snapshot_name(e.path().filename().string())) v.push_back(e.path());
    std::sort(v.begin(), v.end());
    return v;
  }
};

/// Rewrites snapshots.xdmf listing every snapshot of the folder.
void update_collection(const OutputFolder& out) {
  std::vector<std::string> names;
  std::vector<std::size_t> n;
  std::vector<double> times;
  for (const auto& p : out.snapshots()) {
    if (p.filename().string().find("failed") != std::string::npos) continue;
    std::size_t count = 0;
    double time = 0.0;
    read_snapshot_header(p.string(), count, time);
    names.push_back("snapshots/" + p.filename().string());
    n.push_back(count);
    times.push_back(time);
  }
  write_collection_xdmf((out.root / "snapshots.xdmf").string(), names, n, times);
}

/// Writes a snapshot of the series: collectively on several processes (parallel HDF5), then its
/// XDMF and the collection (rank 0).
void save(const OutputFolder& out, const fs::path& file, const Sample& s, const ContactNetwork& net,
          const MaterialTable& mats, const SnapshotMeta& meta) {
  write_snapshot(file.string(), s, net, mats, meta, out.group);
  const std::size_t particles = std::size_t(whole_particles(s, out.group));  // collective for a share
  if (out.writer) {
    write_snapshot_xdmf(file.string(), particles, s.time);
    update_collection(out);
  }
  out.group.barrier();  // the snapshot is there for every rank (a reduction reads its stop)
}

/// Writes the checkpoint (outside the series), collectively like save.
void save_checkpoint(const OutputFolder& out, const Sample& s, const ContactNetwork& net, const MaterialTable& mats,
                     const SnapshotMeta& meta) {
  write_snapshot(out.checkpoint().string(), s, net, mats, meta, out.group);
}

/// Writes the last good state after a failure: rank 0 alone, serially (the other ranks need not be
/// at the same point of the run when one of them fails), or, for a distributed state (Sample::share),
/// all ranks together (its failures are collective: every rank is here).
void save_state(const OutputFolder& out, const fs::path& file, const Sample& s, const ContactNetwork& net,
                const MaterialTable& mats, const SnapshotMeta& meta) {
  if (s.share.active) write_snapshot(file.string(), s, net, mats, meta, out.group);
  else if (out.writer) write_snapshot(file.string(), s, net, mats, meta);
}

/// Analyses a snapshot just written (if the run asks for it) and refreshes the run's analysis.csv.
struct StopAnalysis {
  const CaseSettings& cs;
  const RunOptions& opt;
  const OutputFolder& out;
  FigureJobs* jobs = nullptr;  ///< figures drawn in the background (the run waits for them at its end)
  /// Returns the summary table ("" when analysis is off).
  std::string operator()(const fs::path& snapshot) const {
    if (!opt.analyze) return "";
    AnalyzeOptions a;
    a.settings = cs.analysis;
    a.exports = cs.exports;
    a.figures = opt.figures;
    a.quiet = true;
    a.jobs = jobs;
    a.group = opt.group;  // every rank measures, rank 0 writes
    const std::string table = analyze_snapshot(snapshot.string(), a);
    // The series table is kept current at every stop; its figure is drawn once, when the run ends.
    if (out.writer) collect_series((out.root / "snapshots").string(), (out.root / "analysis.csv").string());
    return table;
  }
  /// Draws OUTPUT/series.png from analysis.csv (waits for it).
  void draw_series() const {
    if (!opt.analyze) return;
    AnalyzeOptions a;
    a.exports = cs.exports;
    a.figures = opt.figures;
    series_figure((out.root / "analysis.csv").string(), a);
  }
};

/// Prints and logs a line (rank 0 of a distributed run; the others say nothing).
struct Reporter {
  std::unique_ptr<LogFile> log;
  bool quiet;
  Reporter(const OutputFolder& out, bool append, bool q)
      : log(out.writer ? std::make_unique<LogFile>((out.root / "log.txt").string(), append) : nullptr),
        quiet(q || !out.writer) {}
  void operator()(const std::string& line) {
    if (!quiet) std::printf("%s\n", line.c_str());
    std::fflush(stdout);
    note(line);
  }
  /// Logs a line without printing it.
  void note(const std::string& line) {
    if (log) log->line(line);
  }
};

/// How far the porosity may rise above its minimum before the remaining stops count as unreachable.
constexpr double kPorosityRise = 0.01;

const char* kHistoryHeader =
    "step,time_s,normalized_time,dt_s,porosity,mean_coordination,contacts,new_contacts,top_z_m,iterations,"
    "factorizations,solves,error_ratio,displacement_ratio,residual,isolated,floating_clusters,t_contacts_s,t_assembly_s,"
    "t_solve_s,t_porosity_s";

/// Sinters s from its current state through the remaining stops; writes snapshots and history.
int sinter_stops(const CaseSettings& cs, const RunOptions& opt, Sample s, ContactNetwork net, SnapshotMeta meta,
                 const OutputFolder& out, Reporter& say, const MaterialTable& mats, FigureJobs& figures) {
  const auto t_start = std::chrono::steady_clock::now();
  std::unique_ptr<SinteringStepper> stepper = make_stepper(cs, opt.group);
  stepper->inject_fault(opt.fault);
  const bool fresh = meta.stage == "green";
  const long resume_step = fresh ? -1 : s.step;
  const bool prepared_share = fresh && s.share.active;  // a share of the green state, made whole below
  if (fresh) {
    prepare_sintering(s, net, cs, *stepper, opt.group, meta.kept_mean_radius);
    meta.stage = "sintering";
    meta.kept_mean_radius = 0.0;  // a green state's
    meta.stops_done = 0;
    meta.eps_rate = 0.0;
  } else {
    stepper->set_dt_next(meta.dt_next);
  }
  // On several processes the implicit stepper works on each rank's share of the state (its own
  // particles, their ghosts and contacts): made here from the owned part each rank read of a
  // sintering snapshot (read_state), or from the whole state every rank read (a green snapshot
  // written before kept_mean_radius was stored); prepare_sintering makes a green share's.
  if (auto* q = dynamic_cast<QuasiStaticSinterer*>(stepper.get()); q && !opt.group.serial() && !prepared_share) {
    if (!s.share.active) {
      Sample whole = std::move(s);
      ContactNetwork whole_net = std::move(net);
      s = Sample{};
      net = ContactNetwork{};
      owned_part(whole, whole_net, opt.group, s, net);
    }
    complete_share(s, net, opt.group, q->ghost_halo(s));
  }
  SINTER_VERIFY(!s.share.active || !opt.group.serial(), std::logic_error, "a share of a state on one process");
  const double tau = cs.sintering.tau(s.mean_radius());
  meta.tau = tau;
  PorosityMeter meter;
  meter.set_group(opt.group);  // the porosity of every step: each rank marks a slab of the voxel layers
  const double margin = cs.analysis.lateral_margin * 2.0 * s.max_radius();
  const double voxel = 2.0 * s.mean_radius() / cs.analysis.voxels_per_diameter;
  const int n_layers = int(cs.layers.size());
  LayeredPorosity lp;  // last measurement: whole sample, each layer, interfaces
  // Returns the porosity the stops refer to (the stop layer's, or the whole sample's).
  auto measure = [&](double* seconds) {
    auto t0 = std::chrono::steady_clock::now();
    const Region reg = measuring_region(s, margin, margin, opt.group);
    if (n_layers > 1) lp = layered_porosity(s, reg, voxel, n_layers, margin, meter);
    else {
      lp.total = meter.porosity(s, reg, voxel);
      lp.total_volumes = particle_volume_porosity(s, reg, {}, opt.group);
    }
    if (seconds) *seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const bool v = cs.stop_on_particle_volumes;
    if (cs.stop_layer >= 0) return (v ? lp.layer_volumes : lp.layer)[std::size_t(cs.stop_layer)];
    return v ? lp.total_volumes : lp.total;
  };
  const std::string what =
      (cs.stop_layer >= 0 ? "porosity of layer " + cs.layers[std::size_t(cs.stop_layer)].name : std::string("porosity")) +
      (cs.stop_on_particle_volumes ? " (particle volumes)" : "");
  double t_por = 0.0;
  double eps = measure(&t_por);
  const double eps_start = eps;
  std::string header = kHistoryHeader;
  if (n_layers > 1) {
    for (const auto& l : cs.layers) header += ",porosity_" + l.name;
    for (int k = 0; k + 1 < n_layers; ++k) header += ",interface_" + std::to_string(k) + "_m";
  }
  header += ",porosity_volumes";  // from the particles' volumes (particle_volume_porosity)
  if (n_layers > 1)
    for (const auto& l : cs.layers) header += ",porosity_volumes_" + l.name;
  std::unique_ptr<HistoryWriter> hist;
  if (out.writer) hist = std::make_unique<HistoryWriter>((out.root / "history.csv").string(), header, resume_step);
  // The whole sample's counts (summed over the ranks for a share: collective).
  auto coordination = [&] {
    return mean_coordination(std::size_t(whole_particles(s, opt.group)),
                             std::size_t(whole_pair_contacts(s, net, opt.group)));
  };
  auto row = [&](const StepRecord& r) {
    const double z = coordination();
    const long contacts = whole_contacts(s, net, opt.group);
    std::ostringstream os;
    os.precision(10);
    os << s.step << "," << s.time << "," << s.time / tau << "," << r.dt << "," << lp.total << "," << z << ","
       << contacts << "," << r.new_contacts << ","
       << s.box.top_z << "," << r.iterations << "," << r.factorizations << "," << r.solves << "," << r.error_ratio << ","
       << r.displacement_ratio << "," << r.residual << "," << r.isolated
       << "," << r.floating << "," << r.t_contacts << "," << r.t_assembly << "," << r.t_solve << "," << t_por;
    if (n_layers > 1) {
      for (double e : lp.layer) os << "," << e;
      for (double z : lp.interfaces) os << "," << z;
    }
    os << "," << lp.total_volumes;
    if (n_layers > 1)
      for (double e : lp.layer_volumes) os << "," << e;
    if (hist) hist->row(os.str());
  };
  if (fresh) row(StepRecord{});
  const bool by_porosity = !cs.stop_porosities.empty();
  const std::size_t nstops = by_porosity ? cs.stop_porosities.size() : cs.stop_times.size();
  const long particles_now = whole_particles(s, opt.group), bonds_now = whole_contacts(s, net, opt.group);
  say("sintering: " + std::to_string(particles_now) + " particles, " + std::to_string(bonds_now) + " bonds, " +
      stepper->describe() + ", tau = " + fmt("%.4g", tau) + " s, " + what + " " + fmt("%.4f", eps) + ", " +
      std::to_string(nstops - std::size_t(meta.stops_done)) + " stops to go");
  Progress bar(opt.quiet, cs.progress_every);
  const double land_tol = 1e-4;
  double eps_rate = meta.eps_rate;
  long steps_here = 0;
  double eps_min = eps, time_min = s.time;  // densest state so far (for unreachable stops)
  long step_min = s.step;
  auto last_checkpoint = std::chrono::steady_clock::now();
  // Writes the checkpoint after a step; step checkpoints reset the solver state as stops do.
  auto checkpoint = [&](bool by_steps) {
    SnapshotMeta m = meta;
    m.dt_next = stepper->dt_next();
    m.porosity = eps;
    m.eps_rate = eps_rate;
    m.label = "checkpoint at step " + std::to_string(s.step) + " (" + what + " " + fmt("%.4f", eps) + ")";
    if (by_steps) {
      stepper->reset_solver_state();  // first: it frees the solver's memory for the write
      sort_contacts_globally(s, net);  // a share: the order a resumed run reads (as at stops)
    }
    save_checkpoint(out, s, net, mats, m);
    last_checkpoint = std::chrono::steady_clock::now();
    say.note(m.label + " -> " + out.checkpoint().string());
  };
  auto fraction = [&] {
    if (by_porosity) return (eps_start - eps) / std::max(1e-12, eps_start - cs.stop_porosities.back());
    return s.time / (cs.stop_times.back() * tau);
  };
  while (std::size_t(meta.stops_done) < nstops) {
    const std::size_t k = std::size_t(meta.stops_done);
    const bool reached = by_porosity ? eps <= cs.stop_porosities[k] + land_tol
                                     : s.time >= cs.stop_times[k] * tau * (1 - 1e-12);
    if (reached) {
      bar.finish();
      meta.stops_done = int(k + 1);
      meta.dt_next = stepper->dt_next();
      meta.porosity = eps;
      meta.eps_rate = eps_rate;
      meta.label = "stop " + std::to_string(k + 1) + " (" + what + " " + fmt("%.4f", eps) + ", t/tau " +
                   fmt("%.5g", s.time / tau) + ")";
      const fs::path file = out.snapshot(int(k + 1), "stop");
      stepper->reset_solver_state();  // first: it frees the solver's memory for the write and the analysis
      sort_contacts_globally(s, net);  // a share: the contacts in the order a resumed run reads them
      save(out, file, s, net, mats, meta);
      const double z = coordination();
      say(meta.label + ": step " + std::to_string(s.step) + ", time " + fmt("%.5g", s.time) + " s, coordination " +
          fmt("%.3f", z) + " -> " + file.string());
      const std::string table = StopAnalysis{cs, opt, out, &figures}(file);
      if (!table.empty()) say.note(table);
      continue;
    }
    SINTER_VERIFY(s.step < cs.max_steps, NumericalError,
                  "reached sintering.max_steps = " << cs.max_steps << " before stop " << k + 1 << " (porosity "
                                                   << eps << ")");
    double cap = 0.0;
    if (by_porosity) {
      if (eps_rate > 0) cap = 1.05 * (eps - cs.stop_porosities[k]) / eps_rate;
    } else {
      cap = cs.stop_times[k] * tau - s.time;
    }
    StepRecord rec;
    try {
      rec = stepper->step(s, net, cap);
    } catch (const NumericalError& e) {
      bar.finish();
      say(std::string("numerical failure: ") + e.what());  // the log holds the reason, not only stderr
      meta.label = "last good state before a numerical failure";
      meta.dt_next = stepper->dt_next();
      meta.porosity = eps;
      const fs::path file = out.root / "snapshots" / "failed_last_good.h5";
      save_state(out, file, s, net, mats, meta);
      say("numerical failure at step " + std::to_string(s.step) + "; last good state saved to " + file.string());
      throw;
    }
    const double eps_new = measure(&t_por);
    if (rec.dt > 0) eps_rate = (eps - eps_new) / rec.dt;
    eps = eps_new;
    if (eps < eps_min) {
      eps_min = eps;
      step_min = s.step;
      time_min = s.time;
    }
    // Past its densest state the porosity rises again (the sample is at the end of what the model
    // describes: lateral surfaces pull in, overlaps grow without bound); a lower stop is unreachable.
    if (by_porosity && eps > eps_min + kPorosityRise) {
      bar.finish();
      const std::size_t k = std::size_t(meta.stops_done);
      std::ostringstream os;
      os << cs.file << ": sintering.stops: stop " << k + 1 << " (" << what << " " << cs.stop_porosities[k]
         << ") cannot be reached: the " << what << " passed its minimum " << fmt("%.4f", eps_min) << " at step "
         << step_min << " (t/tau " << fmt("%.4g", time_min / tau) << ") and has risen to " << fmt("%.4f", eps)
         << " at step " << s.step << "; the stops reached so far are written";
      say(os.str());
      throw InputError(os.str());
    }
    ++steps_here;
    row(rec);
    const bool by_steps = cs.checkpoint_steps > 0 && s.step % cs.checkpoint_steps == 0;
    // A checkpoint is written by all ranks together: one whose clock says it is due makes it due for all.
    const bool by_time = cs.checkpoint_minutes > 0 &&
                         !opt.group.all_true(std::chrono::duration<double>(std::chrono::steady_clock::now() -
                                                                           last_checkpoint).count() <
                                             60.0 * cs.checkpoint_minutes);
    if (by_steps || by_time) checkpoint(by_steps);
    bar.update(fraction(), s.step,
               "eps " + fmt("%.4f", eps) + " t/tau " + fmt("%.4g", s.time / tau) + " it " +
                   std::to_string(rec.iterations));
    SINTER_VERIFY(std::isfinite(eps), NumericalError, "porosity is not finite at step " << s.step);
  }
  bar.finish();
  std::error_code ec;
  if (out.writer) fs::remove(out.checkpoint(), ec);  // every stop is written: nothing left to resume from it
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  say("sintering done: " + std::to_string(steps_here) + " steps in " + fmt("%.2f", wall) + " s, final " + what + " " +
      fmt("%.4f", eps));
  if (const std::string sum = stepper->solver_summary(); !sum.empty()) say(sum);
  StopAnalysis{cs, opt, out, &figures}.draw_series();
  figures.wait_all();
  return 0;
}

const char* kReductionHeader =
    "increment,volume_loss,radius_factor,porosity,e8_porosity,height_m,extent_x_m,extent_y_m,shrink_z,shrink_x,"
    "shrink_y,height_shrink,extent_x_shrink,pore_surface_per_m,tpb_total_per_m2,tpb_active_per_m2,mean_coordination,bonds,bonds_lost,"
    "contacts_gained,touching_contacts,loose,detached_clusters,newton_iterations,rounds,cutbacks,residual,"
    "factorizations,t_assembly_s,t_solve_s,t_contacts_s,t_analysis_s";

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

/// Reduces the sintered state in `from` as [reduction] says, writing into folder out_root:
/// history.csv (one row per increment, row 0 = before reduction), log lines through say, and a
/// snapshot (with its analysis) at each record volume loss.
void reduce_from(const CaseSettings& cs, const RunOptions& opt, const fs::path& from, const fs::path& out_root,
                 Reporter& say, FigureJobs& figures) {
  const auto t_start = std::chrono::steady_clock::now();
  Sample s;
  ContactNetwork net;
  MaterialTable snap_mats;
  SnapshotMeta meta;
  // On several processes each rank reads its part of the sintered state and reduces its share of it
  // (Reducer: its own particles, their ghosts and contacts); no rank holds the whole.
  std::string stage;
  {
    std::size_t n = 0;
    double time = 0.0;
    read_snapshot_header(from.string(), n, time, &stage);
  }
  SINTER_VERIFY(stage == "sintering", InputError,
                "reduction starts from a sintered state; " << from.string() << " is a " << stage << " snapshot");
  if (opt.group.serial()) {
    read_snapshot(from.string(), s, net, snap_mats, meta);
  } else {
    read_snapshot_part(from.string(), opt.group, s, net, snap_mats, meta);
    complete_share(s, net, opt.group, Reducer::ghost_halo(s));
  }
  int reducing = -1, product = -1;
  const MaterialTable mats = reduction_materials(cs, snap_mats, reducing, product);
  ReductionSettings set = cs.reduction;
  set.material = reducing;
  OutputFolder out(out_root.string(), opt.group);
  if (out.writer)
    for (const auto& p : out.snapshots()) fs::remove(p);
  // Inexact Newton: each linear solve to linear_rtol; with CHOLMOD a factor is reused as the CG
  // preconditioner while it converges fast (measured on nio-ysz: 40 s against 85 s, same result).
  SolverOptions so = cs.solver;
  so.rtol = set.linear_rtol;
  set_factor_reuse(so, set.cholmod_lagged);
  so.cholmod_drop_zero_blocks = true;  // broken bonds and near pairs are zero blocks of the pattern
  Reducer red(s, net, mats, set, make_linear_solver(so, opt.group), opt.group);  // split over the ranks like the sintering
  red.inject_fault(opt.fault);
  const double column = 2.0 * s.mean_radius();
  const double bottom0 = column_bottom_height(red.sample(), {}, column, opt.group);
  const ProcessGroup over = share_group(s, opt.group);  // what whole-sample sums go over
  // Solid fraction of the reducing material (E8's Φ_NiO): its share of the particle volume.
  std::vector<double> vol{0.0, 0.0};  // reducing, all
  for (std::size_t k = 0; k < std::size_t(owned_count(s)); ++k) {
    if (mats.items[std::size_t(s.p.material[k])].phase == Phase::Fugitive) continue;
    const double v = s.p.radius[k] * s.p.radius[k] * s.p.radius[k];
    vol[1] += v;
    if (s.p.material[k] == reducing) vol[0] += v;
  }
  over.sum_in_place(vol);
  const double phi = vol[1] > 0 ? vol[0] / vol[1] : 0.0;
  MicrostructureReport before;
  std::unique_ptr<HistoryWriter> hist;
  if (out.writer) hist = std::make_unique<HistoryWriter>((out.root / "history.csv").string(), kReductionHeader, -1);
  const std::string source = from.filename().string();
  say("reduction of " + source + ": " + std::to_string(whole_particles(s, opt.group)) + " particles, " +
      std::to_string(whole_contacts(s, net, opt.group)) + " bonds, " +
      cs.materials.items[std::size_t(cs.reduction.material)].name + " fraction " + fmt("%.3f", phi) +
      ", to volume loss " + fmt("%.3f", set.volume_loss) + " in " + std::to_string(set.increments) + " increments, " +
      red.solver().name());
  // The state as the analysis and the snapshots see it: the product material for reduced particles.
  auto current = [&](Sample& view) {
    view = red.sample();
    if (product >= 0 && red.volume_loss() > 0)
      for (auto& m : view.p.material)
        if (m == reducing) m = product;
  };
  // Sample size by second moments of the centres (σ_z, σ_x, σ_y): robust against surface roughness
  // and exact for a homogeneous shrinkage; shrink = 1 − σ/σ_before.
  auto spread = [&]() {
    const Sample& r = red.sample();
    const std::size_t own = std::size_t(owned_count(r));
    std::vector<double> m{0.0, 0.0, 0.0, double(own)}, q{0.0, 0.0, 0.0};
    for (std::size_t k = 0; k < own; ++k)
      for (int d = 0; d < 3; ++d) m[std::size_t(d)] += r.p.x[k][d];
    over.sum_in_place(m);
    const Vec3 mean = Vec3(m[0], m[1], m[2]) / m[3];
    for (std::size_t k = 0; k < own; ++k)
      for (int d = 0; d < 3; ++d) q[std::size_t(d)] += (r.p.x[k][d] - mean[d]) * (r.p.x[k][d] - mean[d]);
    over.sum_in_place(q);
    return Vec3((Vec3(q[0], q[1], q[2]) / m[3]).cwiseSqrt());
  };
  const Vec3 spread0 = spread();
  auto shrinkage = [&]() { return Vec3(Vec3::Ones() - spread().cwiseQuotient(spread0)); };
  auto row = [&](int k, const IncrementRecord& r, const MicrostructureReport& rep, double t_an) {
    const ReductionCounts c = red.counts();
    const Vec3 sh = shrinkage();
    std::ostringstream os;
    os.precision(10);
    os << k << "," << r.volume_loss << "," << r.radius_factor << "," << rep.porosity << ","
       << e8_porosity(before.porosity, r.volume_loss, phi) << "," << rep.height << "," << rep.extent_x << ","
       << rep.extent_y << "," << sh.z() << "," << sh.x() << "," << sh.y() << "," << 1.0 - rep.height / before.height << ","
       << 1.0 - rep.extent_x / before.extent_x << "," << rep.pore_surface << "," << rep.tpb_total << ","
       << rep.tpb_active << "," << rep.mean_coordination << "," << c.bonds << "," << c.bonds_broken << ","
       << c.contacts << "," << c.touching << "," << c.loose << "," << c.detached_clusters << ","
       << r.newton_iterations << "," << r.rounds << "," << r.cutbacks << "," << r.residual << ","
       << r.factorizations << "," << r.t_assembly << "," << r.t_solve << "," << r.t_contacts << "," << t_an;
    if (hist) hist->row(os.str());
  };
  auto measure = [&](double& seconds) {
    const auto t0 = std::chrono::steady_clock::now();
    Sample view;
    current(view);
    MicrostructureReport rep = analyze_microstructure(view, red.network(), mats, cs.analysis, nullptr, opt.group);
    seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return rep;
  };
  double t_an = 0.0;
  before = measure(t_an);
  IncrementRecord rec0;
  row(0, rec0, before, t_an);
  // Increments: equal steps of ΔV, plus the record points.
  std::vector<double> targets;
  for (int k = 1; k <= set.increments; ++k) targets.push_back(set.volume_loss * k / set.increments);
  for (double r : set.records) targets.push_back(r);
  std::sort(targets.begin(), targets.end());
  targets.erase(std::unique(targets.begin(), targets.end(), [](double a, double b) { return std::abs(a - b) < 1e-12; }),
                targets.end());
  const std::string green = find_green(from.string());
  Progress bar(opt.quiet, 1);
  std::size_t next_record = 0;
  int index = 0;
  long newton = 0, factorizations = 0;
  for (std::size_t k = 0; k < targets.size(); ++k) {
    IncrementRecord rec;
    try {
      rec = red.advance_to(targets[k]);
    } catch (const NumericalError& e) {
      bar.finish();
      say(std::string("numerical failure: ") + e.what());
      Sample view;
      current(view);
      SnapshotMeta fm = meta;
      fm.stage = "reduction";
      fm.label = "last equilibrium before a numerical failure (volume loss " + fmt("%.4f", red.volume_loss()) + ")";
      const fs::path file = out.root / "snapshots" / "failed_last_good.h5";
      save_state(out, file, view, red.network(), mats, fm);
      say("reduction failed after volume loss " + fmt("%.4f", red.volume_loss()) + "; last equilibrium saved to " +
          file.string());
      throw;
    }
    // Keep the bottom surface where it was: the sample shrinks about its middle, not about z = 0.
    red.translate(Vec3(0, 0, bottom0 - column_bottom_height(red.sample(), {}, column, opt.group)));
    newton += rec.newton_iterations;
    factorizations += rec.factorizations;
    const MicrostructureReport rep = measure(t_an);
    row(int(k + 1), rec, rep, t_an);
    bar.update(double(k + 1) / double(targets.size()), long(k + 1),
               "dV " + fmt("%.3f", rec.volume_loss) + " eps " + fmt("%.4f", rep.porosity) + " newton " +
                   std::to_string(rec.newton_iterations));
    if (next_record < set.records.size() && std::abs(targets[k] - set.records[next_record]) < 1e-12) {
      ++next_record;
      Sample view;
      current(view);
      SnapshotMeta rm = meta;
      rm.stage = "reduction";
      rm.porosity = rep.porosity;
      rm.label = "reduced to volume loss " + fmt("%.3f", rec.volume_loss) + " from " + source;
      const fs::path file = out.snapshot(++index, "dv" + fmt("%.3f", rec.volume_loss));
      save(out, file, view, red.network(), mats, rm);
      bar.finish();
      const Vec3 sh = shrinkage();
      say(rm.label + ": porosity " + fmt("%.4f", rep.porosity) + " (E8 " +
          fmt("%.4f", e8_porosity(before.porosity, rec.volume_loss, phi)) + "), shrinkage z " +
          fmt("%.4f", sh.z()) + " x " + fmt("%.4f", sh.x()) + ", TPB " + fmt("%.4g", rep.tpb_total) +
          " m^-2 -> " + file.string());
      if (opt.analyze) {
        AnalyzeOptions a;
        a.settings = cs.analysis;
        a.exports = cs.exports;
        a.figures = opt.figures;
        a.quiet = true;
        a.jobs = &figures;
        a.green = green;
        a.group = opt.group;
        say.note(analyze_snapshot(file.string(), a));
        if (out.writer) collect_series((out.root / "snapshots").string(), (out.root / "analysis.csv").string());
      }
    }
  }
  bar.finish();
  const ReductionCounts c = red.counts();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  say("reduction done: " + std::to_string(targets.size()) + " increments, " + std::to_string(newton) +
      " Newton iterations, " + std::to_string(factorizations) + " factorizations, " + std::to_string(c.bonds_broken) +
      " bonds lost, " + std::to_string(c.contacts) + " contacts gained, " + std::to_string(c.loose) +
      " loose particles, " + std::to_string(c.detached_clusters) + " detached clusters, " + fmt("%.2f", wall) + " s");
  if (const std::string sum = red.solver().summary(); !sum.empty()) say(sum);
  if (s.share.active)
    say("distributed state: each process reduced its share, " + std::to_string(red.ghost_refreshes()) +
        " ghost fetches after the first");
}

/// The metadata of a green snapshot, from the packing's sums.
SnapshotMeta green_meta(const Sample& s, const PackingSums& sums, const std::string& hash) {
  SnapshotMeta meta;
  meta.stage = "green";
  meta.case_hash = hash;
  meta.label = "green packing";
  meta.porosity = 1.0 - sums.volume / (s.box.lx * s.box.ly * s.box.top_z);
  meta.kept_mean_radius = sums.kept_mean_radius();
  return meta;
}

}  // namespace

Sample pack_stage(const CaseSettings& cs, std::string* summary, const ProcessGroup& group, PackingSums* sums,
                  bool share) {
  PackingReport rep;
  PackingSums sum;
  Sample s;
  if (share && !group.serial()) {
    // Each rank's part of the packing goes to its owner in the green state's spatial order (the
    // cell of spatial_order: twice the mean radius of the whole in id order).
    s = pack_stack_part(cs.layers, cs.materials, cs.packing, &rep, &sum, group);
    int begin = 0, n = 0;
    s.p = spatial_part(s.p, 2.0 * sum.radius / double(sum.particles), group, begin, n);
    s.share = Share{true, n, begin, int(s.p.size()), {}, 0.0, 0.0};
    set_whole_radii(s, group);
  } else {
    s = pack_stack(cs.layers, cs.materials, cs.packing, &rep, group, &sum);
    s.p.reorder(spatial_order(s));  // as a share has it: a green snapshot is the same on any process count
  }
  if (sums) *sums = sum;
  if (summary) {
    std::ostringstream os;
    os << "packing: " << sum.particles << " particles, box " << cs.packing.lx << " x " << cs.packing.ly << " x "
       << s.box.top_z << " m, green porosity " << fmt("%.4f", rep.porosity) << " (without pore formers), "
       << rep.bonded_pairs << " adhesive bonds, max overlap " << fmt("%.3g", rep.max_overlap) << " R*, residual "
       << fmt("%.2g", rep.residual) << (rep.residual > cs.packing.tolerance ? " (above packing.tolerance!)" : "") << ", "
       << rep.sweeps << " sweeps, " << fmt("%.2f", rep.seconds) << " s";
    if (!group.serial()) os << "; at most " << rep.largest_part << " particles on one process (its own and ghosts)";
    *summary = os.str();
  }
  return s;
}

void prepare_sintering(Sample& s, ContactNetwork& net, const CaseSettings& cs, SinteringStepper& stepper,
                       const ProcessGroup& group, double kept_mean_radius) {
  SINTER_VERIFY(!s.share.active || int(s.p.size()) == s.share.n_owned, std::logic_error,
                "prepare_sintering: a share of a green state has no ghosts");
  remove_fugitive(s, cs.materials);
  if (!s.share.active) {
    s.p.reorder(spatial_order(s));  // neighbours close in memory: assembly and K·x stay in cache at large N
  } else {
    // The same order without any rank holding the whole (the whole's kept particles, in id order,
    // have this mean radius and lowest corner).
    auto* q = dynamic_cast<QuasiStaticSinterer*>(&stepper);
    SINTER_VERIFY(q && kept_mean_radius > 0, std::logic_error, "prepare_sintering: a share needs the implicit stepper");
    int begin = 0, n = 0;
    s.p = spatial_part(s.p, 2.0 * kept_mean_radius, group, begin, n);
    s.share = Share{true, n, begin, int(s.p.size()), {}, 0.0, 0.0};
    set_whole_radii(s, group);
  }
  s.box.periodic_xy = false;  // free lateral surfaces: bonds across the former boundary are not formed
  s.box.top = cs.top;
  s.time = 0.0;
  s.step = 0;
  net.clear();
  if (s.share.active) complete_share(s, net, group, dynamic_cast<QuasiStaticSinterer&>(stepper).ghost_halo(s));
  stepper.update_contacts(s, net);
  if (s.share.active) sort_contacts_globally(s, net);  // the order of a share made from the whole
}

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

namespace {
/// True when sintering works on each rank's share of the state (several processes, the implicit
/// stepper; see sinter_stops).
bool shares_state(const CaseSettings& cs, const ProcessGroup& group) {
  return !group.serial() && cs.method != SinteringMethod::Explicit;
}

/// Reads a snapshot to sinter from (collective on a group): a state that will be sintered on shares
/// is read by ranges, each rank its owned part (read_snapshot_part), so that no rank holds the
/// whole; a green state without its packing's kept_mean_radius (written before it was stored) and a
/// run on one process read it whole.
void read_state(const std::string& path, const CaseSettings& cs, const ProcessGroup& group, Sample& s,
                ContactNetwork& net, MaterialTable& mats, SnapshotMeta& meta) {
  std::size_t n = 0;
  double time = 0.0;
  std::string stage;
  if (shares_state(cs, group)) read_snapshot_header(path, n, time, &stage);
  if (stage == "sintering" || stage == "green") {
    read_snapshot_part(path, group, s, net, mats, meta);
    if (stage == "sintering" || group.all_true(meta.kept_mean_radius > 0)) return;
  }
  read_snapshot(path, s, net, mats, meta);
}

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
}  // namespace

int run_case(const CaseSettings& cs, const RunOptions& opt) {
  const MemoryEstimate mem = estimate_run_memory(cs);
  check_memory(cs, mem, opt.memory_limit);
  OutputFolder out(opt.output_override.empty() ? cs.output_directory : opt.output_override, opt.group);
  const std::string hash = case_hash(cs.file);
  const auto snaps = out.snapshots();
  out.group.barrier();  // every rank has listed the snapshots before rank 0 may remove them
  const bool resuming = opt.resume && !snaps.empty();
  Reporter say(out, resuming, opt.quiet);
  say("sinter " + cs.name + ": " + cs.file + (resuming ? " (resume)" : ""));
  say.note(describe(mem));
  Sample s;
  ContactNetwork net;
  SnapshotMeta meta;
  MaterialTable mats = cs.materials;
  FigureJobs figures;  // stop figures are drawn while sintering goes on
  if (resuming) {
    fs::path last = snaps.back();
    read_state(last.string(), cs, opt.group, s, net, mats, meta);
    // A checkpoint later than the newest snapshot is where the run got to; an unreadable one (a
    // crash cannot leave a partial one: it is renamed into place) is reported and passed over.
    if (fs::exists(out.checkpoint())) {
      Sample cs_s;
      ContactNetwork cs_net;
      MaterialTable cs_mats;
      SnapshotMeta cs_meta;
      try {
        read_state(out.checkpoint().string(), cs, opt.group, cs_s, cs_net, cs_mats, cs_meta);
        if (cs_meta.stage == "sintering" && cs_s.step > s.step) {
          s = std::move(cs_s);
          net = std::move(cs_net);
          mats = std::move(cs_mats);
          meta = std::move(cs_meta);
          last = out.checkpoint();
        }
      } catch (const std::runtime_error& e) {
        say("ignoring the checkpoint " + out.checkpoint().string() + ": " + e.what());
      }
    }
    SINTER_VERIFY(meta.case_hash == hash, InputError,
                  "cannot resume from " << last.string() << ": it was written for a different case file (hash "
                                        << meta.case_hash << ", case.toml now " << hash << ")");
    say("resuming from " + last.string() + " (" + meta.stage + ", step " + std::to_string(s.step) + ")" +
        (s.share.active ? ", each process reading its part" : ""));
  } else if (out.writer) {
    for (const auto& p : snaps) fs::remove(p);
    fs::remove(out.root / "snapshots" / "failed_last_good.h5");
    fs::remove(out.checkpoint());
  }
  PackingSums sums;
  if (!resuming) {
    // On several processes sintering on shares, no rank holds the whole packing (pack_stage).
    std::string summary;
    s = pack_stage(cs, &summary, opt.group, &sums, shares_state(cs, opt.group));
    say(summary);
    if (s.share.active)
      say(cs.packing.placement == Placement::Tiled
              ? "distributed state: each process placed and relaxed its own tiles and holds its share of the green state"
              : "distributed state: every process placed the whole sample ([packing] placement = \"sequential\"), then "
                "relaxed its own particles and holds its share of the green state");
    meta = green_meta(s, sums, hash);
    save(out, out.snapshot(0, "green"), s, net, mats, meta);
    const std::string table = StopAnalysis{cs, opt, out, &figures}(out.snapshot(0, "green"));
    if (!table.empty()) say.note(table);
  }
  const int rc = sinter_stops(cs, opt, s, net, meta, out, say, mats, figures);
  if (cs.has_reduction)
    for (int stop : cs.reduction.from_stops)
      reduce_from(cs, opt, out.snapshot(stop, "stop"), out.root / ("reduction_stop" + std::to_string(stop)), say, figures);
  figures.wait_all();
  return rc;
}

int pack_case(const CaseSettings& cs, const RunOptions& opt, const std::string& out_file) {
  OutputFolder out(opt.output_override.empty() ? cs.output_directory : opt.output_override, opt.group);
  Reporter say(out, false, opt.quiet);
  std::string summary;
  PackingSums sums;
  Sample s = pack_stage(cs, &summary, opt.group, &sums, true);  // a share on several processes
  say(summary);
  const SnapshotMeta meta = green_meta(s, sums, case_hash(cs.file));
  const fs::path file = out_file.empty() ? out.snapshot(0, "green") : fs::path(out_file);
  save(out, file, s, ContactNetwork{}, cs.materials, meta);
  say("green snapshot: " + file.string());
  const std::string table = StopAnalysis{cs, opt, out}(file);
  if (!table.empty()) say.note(table);
  return 0;
}

int sinter_case(const CaseSettings& cs, const RunOptions& opt, const std::string& from) {
  const MemoryEstimate mem = checked_estimate(cs, opt, from);
  OutputFolder out(opt.output_override.empty() ? cs.output_directory : opt.output_override, opt.group);
  Reporter say(out, true, opt.quiet);
  say.note(describe(mem));
  Sample s;
  ContactNetwork net;
  SnapshotMeta meta;
  MaterialTable mats;
  read_state(from, cs, opt.group, s, net, mats, meta);
  meta.case_hash = case_hash(cs.file);
  say("sintering from " + from + " (" + meta.stage + ", step " + std::to_string(s.step) + ")" +
      (s.share.active ? ", each process reading its part" : ""));
  FigureJobs figures;
  return sinter_stops(cs, opt, s, net, meta, out, say, mats, figures);
}

}  // namespace sinter

namespace sinter {

int reduce_case(const CaseSettings& cs, const RunOptions& opt, const std::string& from) {
  SINTER_VERIFY(cs.has_reduction, InputError, cs.file << " has no [reduction] table (it says which material reduces)");
  SINTER_VERIFY(fs::is_regular_file(from), InputError, from << ": no such snapshot");
  const MemoryEstimate mem = checked_estimate(cs, opt, from);
  const fs::path root = opt.output_override.empty()
                            ? fs::path(cs.output_directory) / ("reduction_" + fs::path(from).stem().string())
                            : fs::path(opt.output_override);
  OutputFolder out(root.string(), opt.group);
  Reporter say(out, false, opt.quiet);
  say.note(describe(mem));
  FigureJobs figures;
  reduce_from(cs, opt, from, out.root, say, figures);
  figures.wait_all();
  return 0;
}

}  // namespace sinter
