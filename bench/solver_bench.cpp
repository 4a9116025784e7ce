/// sinter_bench: cost of one implicit sintering step on a given state, stage by stage and backend by
/// backend (contact detection, assembly, linear solve), plus the memory-bandwidth limit of the
/// sparse matrix–vector product. Prints one JSON object per run on stdout (bench/README.md).
///
///   sinter_bench --case DIR --state SNAPSHOT [--backend NAME] [--repeat N] [--dt S] [-- PETSc options]
///
/// The state is prepared as `sinter sinter` would (a green snapshot loses its pore formers and gets
/// its sintering bonds); dt defaults to the snapshot's step proposal (s).
#include <malloc.h>
#include <sys/resource.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <nlohmann/json.hpp>

#include "app/huge_pages.hpp"
#include "app/pipeline.hpp"
#include "core/error.hpp"
#include "io/case_file.hpp"
#include "io/snapshot.hpp"
#include "parallel/partition.hpp"
#include "solvers/backend_registry.hpp"
#include "solvers/cholmod_solver.hpp"
#include "solvers/petsc_solver.hpp"
#include "solvers/quasi_static_sintering.hpp"

using namespace sinter;

namespace {
double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
// Resident set now (MB), from /proc/self/statm.
double current_rss_mb() {
  long pages = 0, resident = 0;
  if (FILE* f = std::fopen("/proc/self/statm", "r")) {
    if (std::fscanf(f, "%ld %ld", &pages, &resident) != 2) resident = 0;
    std::fclose(f);
  }
  return double(resident) * double(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}
// Peak resident set since the last reset_peak_rss() (VmHWM of /proc/self/status), MB.
double hwm_mb() {
  double kb = 0;
  if (FILE* f = std::fopen("/proc/self/status", "r")) {
    char line[256];
    while (std::fgets(line, sizeof line, f))
      if (std::sscanf(line, "VmHWM: %lf kB", &kb) == 1) break;
    std::fclose(f);
  }
  return kb / 1024.0;
}
// Resets the peak resident set to the current one (Linux: "5" to /proc/self/clear_refs), after
// handing the heap's free pages back to the system (glibc keeps freed memory mapped otherwise, and
// the peak of what follows could never be read below the memory of what was freed before it).
void reset_peak_rss() {
#ifdef __GLIBC__
  malloc_trim(0);
#endif
  if (FILE* f = std::fopen("/proc/self/clear_refs", "w")) {
    std::fputs("5", f);
    std::fclose(f);
  }
}
double peak_rss_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_maxrss) / 1024.0;
}
}  // namespace

int main(int argc, char** argv) {
  restart_with_huge_pages(argv);  // as sinter does (app/huge_pages.hpp)
  CLI::App app{"Cost of one implicit sintering step, stage by stage (bench/README.md)"};
  std::string case_dir, state, backend = SolverOptions{}.backend, ordering, near_null, numbering = "morton";
  int repeat = 3, steps = 0;
  bool assembled = false;
  bool replicated = false;
  double dt = 0.0;
  std::vector<std::string> petsc_args;
  app.add_option("--case", case_dir, "case directory (sintering law and solver options)")->required();
  app.add_option("--state", state, "snapshot to take the step from")->required();
  app.add_option("--backend", backend, "a registered backend: " + backend_name_list() + " (factorizations fresh)");
  app.add_option("--ordering", ordering, "CHOLMOD ordering (overrides solver.cholmod_ordering)");
  app.add_option("--near-null-space", near_null, "PETSc: rigid | translations (overrides solver.near_null_space)");
  app.add_option("--numbering", numbering, "particle numbering of a green state: morton (as sinter) | slabs (experiment)");
  app.add_flag("--assembled", assembled, "PETSc: K·x from the assembled matrix (solver.matrix_free = false)");
  app.add_flag("--replicated", replicated,
               "several processes: the steps keep the whole state on every rank (as before the distributed state)");
  app.add_option("--repeat", repeat, "repetitions; the minimum time is reported")->check(CLI::PositiveNumber);
  app.add_option("--steps", steps,
                 "then run this many sintering steps as a run would (step control, warm starts, the case's "
                 "reuse of factorizations or preconditioners) and report the time per step");
  app.add_option("--dt", dt, "step length for the step-averaged viscosities, s (default: the snapshot's proposal)");
  app.add_option("petsc", petsc_args, "PETSc options after --");
  app.allow_extras(false);
  CLI11_PARSE(app, argc, argv);
  try {
    // The case's settings with the command line's overrides (for the one-step measurement and the steps).
    const auto load_settings = [&] {
      CaseSettings c = load_case(case_dir + "/case.toml");
      c.solver.backend = backend;
      if (!ordering.empty()) c.solver.cholmod_ordering = ordering;
      if (!near_null.empty()) c.solver.near_null_space = near_null;
      if (assembled) c.solver.matrix_free = false;
      return c;
    };
    CaseSettings cs = load_settings();
    cs.solver.lag_max_iterations = 0;  // every repetition measures a fresh setup
    cs.solver.petsc_lagged = false;
    std::unique_ptr<PetscEnvironment> petsc;
    const bool reads_petsc = find_backend(backend).reads_petsc_options;
    if (reads_petsc) petsc = std::make_unique<PetscEnvironment>(petsc_args);
    // Under mpirun (PETSc backend): the systems are split over the processes, as in a distributed run.
    const ProcessGroup group = petsc ? ProcessGroup(MPI_COMM_WORLD) : ProcessGroup();
    Sample s;
    ContactNetwork net;
    SnapshotMeta meta;
    MaterialTable mats;
    read_snapshot(state, s, net, mats, meta);
    auto owned = std::make_unique<QuasiStaticSinterer>(make_sintering_laws(cs), cs.control,
                                                       make_linear_solver(cs.solver, group), group);
    QuasiStaticSinterer& stepper = *owned;
    if (meta.stage == "green") prepare_sintering(s, net, cs, stepper);
    if (numbering == "slabs") {  // renumber slab by slab instead of sinter's Morton curve
      s.p.reorder(spatial_order(s, SpatialOrder::Slabs));
      net.clear();
      stepper.update_contacts(s, net);
    }
    if (dt <= 0) dt = meta.dt_next;
    nlohmann::json out;
    out["state"] = state;
    out["backend"] = backend;
    out["numbering"] = numbering;
    if (dynamic_cast<CholmodSolver*>(&stepper.solver())) out["ordering"] = cs.solver.cholmod_ordering;
    if (reads_petsc) out["near_null_space"] = cs.solver.near_null_space;
    out["particles"] = s.p.size();
    out["processes"] = group.size();  // the K·x and copy figures below are rank 0's rows alone
    out["contacts"] = net.size();
    const char* tunables = std::getenv("GLIBC_TUNABLES");
    out["glibc_tunables"] = tunables ? tunables : "";  // glibc.malloc.hugetlb=1: transparent huge pages
    out["dt_s"] = dt;

    // Contact detection: a full cell-list pass that finds every touching pair (no new ones here).
    double t_det = 1e300;
    for (int r = 0; r < repeat; ++r) {
      ContactNetwork copy = net;
      const double t0 = now();
      stepper.update_contacts(s, copy);
      t_det = std::min(t_det, now() - t0);
    }
    out["t_contacts_s"] = t_det;

    double t_asm = 1e300, t_solve = 1e300, t_first = 0.0;
    int iterations = 0;
    Eigen::VectorXd V;
    auto* ch = dynamic_cast<CholmodSolver*>(&stepper.solver());
    double t_an = 1e300, t_fa = 1e300;
    for (int r = 0; r < repeat; ++r) {
      const CholmodSolver::Timings before = ch ? ch->timings() : CholmodSolver::Timings{};
      stepper.solver().invalidate();
      V.resize(0);  // zero initial guess: every repetition is a fresh solve
      const double t0 = now();
      const StepRecord rec = stepper.solve_at(s, net, net.a2, V, dt);
      if (r == 0) t_first = now() - t0;
      t_asm = std::min(t_asm, rec.t_assembly);
      t_solve = std::min(t_solve, rec.t_solve);
      iterations = rec.iterations;
      if (ch) {
        t_an = std::min(t_an, ch->timings().analyse - before.analyse);
        t_fa = std::min(t_fa, ch->timings().factorize - before.factorize);
      }
      out["residual"] = rec.residual;
    }
    out["t_first_step_s"] = t_first;  // includes building the sparsity pattern (and CHOLMOD's analysis)
    out["t_assembly_s"] = t_asm;
    out["t_solve_s"] = t_solve;
    out["iterations"] = iterations;
    if (ch) {
      const CholmodSolver::Timings t = ch->timings();
      out["cholmod_analyse_s"] = t_an;  // minimum over the repetitions, as the other times
      out["cholmod_factorize_s"] = t_fa;
      out["cholmod_apply_s"] = t.applications ? t.apply / double(t.applications) : 0.0;
      out["factor_nonzeros"] = t.factor_nonzeros;
      out["factor_gflop"] = t.factor_flops * 1e-9;
    }

    // The limit: one K·x against a plain copy of the same number of bytes.
    const CsrMatrix& K = stepper.assembler().matrix();
    Eigen::VectorXd x = Eigen::VectorXd::Ones(K.n), y(K.n);
    const double bytes = double(K.val.size()) * (8 + 4) + double(K.rowptr.size()) * 4 + 3.0 * 8 * K.n;
    const int reps = std::max(5, int(2e9 / std::max(bytes, 1.0)));
    double t0 = now();
    for (int r = 0; r < reps; ++r) K.multiply(x, y);
    const double t_spmv = (now() - t0) / reps;
    const std::size_t nbytes = std::size_t(bytes);
    std::vector<char> src(nbytes, 1), dst(nbytes);
    t0 = now();
    for (int r = 0; r < reps; ++r) {
      std::memcpy(dst.data(), src.data(), src.size());
      src[std::size_t(r) % src.size()] = dst[std::size_t(r * 7) % dst.size()];
    }
    const double t_copy = (now() - t0) / reps;
    if (const ContactOperator& op = stepper.assembler().contact_operator(); !op.empty()) {
      // The same product from the contacts' blocks (solver.matrix_free): 56 bytes per contact plus
      // the vectors, which are the operator's local ones (the rank's nodes and ghosts).
      std::vector<double> xo(std::size_t(op.n_dofs()), 1.0), yo(xo.size());
      t0 = now();
      for (int r = 0; r < reps; ++r) op.multiply(xo.data(), yo.data());
      const double t_op = (now() - t0) / reps;
      out["t_operator_s"] = t_op;
      out["operator_gb_per_s"] = (double(op.size()) * 56 + 2.0 * 8 * double(xo.size())) / t_op * 1e-9;
    }
    out["matrix_nonzeros"] = K.val.size();
    out["matrix_explicit_zeros"] = std::count(K.val.begin(), K.val.end(), 0.0);  // pattern kept for near pairs
    out["t_spmv_s"] = t_spmv;
    out["spmv_gb_per_s"] = bytes / t_spmv * 1e-9;
    out["copy_gb_per_s"] = 2.0 * bytes / t_copy * 1e-9;  // read + write
    out["solve_in_spmv"] = t_solve / t_spmv;
    out["peak_rss_mb"] = peak_rss_mb();
    out["rss_before_steps_mb"] = current_rss_mb();

    if (steps > 0) {
      owned.reset();  // one stepper at a time, as in a run
      std::vector<char>().swap(src);  // the copy buffers of the bandwidth test
      std::vector<char>().swap(dst);
      reset_peak_rss();
      out["rss_steps_start_mb"] = current_rss_mb();  // after the first stepper was freed and the heap trimmed
      // Steps as in a run: a new stepper with the case's own solver settings (reuse included).
      const CaseSettings run_cs = load_settings();
      QuasiStaticSinterer runner(make_sintering_laws(run_cs), run_cs.control, make_linear_solver(run_cs.solver, group),
                                 group);
      runner.set_dt_next(dt);  // --dt, or the snapshot's proposal
      if (!group.serial() && !replicated) {  // each rank keeps its share of the state, as sinter run does
        Sample whole = std::move(s);
        ContactNetwork whole_net = std::move(net);
        s = Sample{};
        net = ContactNetwork{};
        make_share(whole, whole_net, group, runner.ghost_halo(whole), s, net);
      }
      if (!group.serial() && !replicated) {  // the whole state is gone: its memory does not count
        reset_peak_rss();
        out["rss_steps_start_mb"] = current_rss_mb();
      }
      out["distributed_state"] = s.share.active;
      std::vector<double> wall;
      long its = 0, solves = 0, setups = 0;
      double t_contacts = 0, t_assembly = 0, t_solve = 0;
      const double top0 = s.box.top_z;
      for (int k = 0; k < steps; ++k) {
        const double t0 = now();
        const StepRecord rec = runner.step(s, net);
        wall.push_back(now() - t0);
        its += rec.iterations;
        solves += rec.solves;
        setups += rec.factorizations;
        t_contacts += rec.t_contacts;
        t_assembly += rec.t_assembly;
        t_solve += rec.t_solve;
      }
      double later = 0.0;
      for (std::size_t k = 1; k < wall.size(); ++k) later += wall[k];
      out["steps"] = steps;
      out["steps_wall_s"] = wall;                    // each step: contacts, assembly, solves, move
      out["t_step_first_s"] = wall[0];                // includes building the pattern and the first setup
      out["t_step_mean_later_s"] = steps > 1 ? later / (steps - 1) : wall[0];
      out["steps_iterations"] = its;
      out["steps_solves"] = solves;
      out["steps_setups"] = setups;                   // factorizations or preconditioner setups
      out["steps_t_contacts_s"] = t_contacts;         // totals over the steps, by stage
      out["steps_t_assembly_s"] = t_assembly;
      out["steps_t_solve_s"] = t_solve;
      out["steps_strain"] = 1.0 - s.box.top_z / top0;  // of the plate, over the steps
      out["steps_solver_summary"] = runner.solver_summary();
      if (auto* ps = dynamic_cast<PetscSolver*>(&runner.solver())) out["steps_operator_products"] = ps->operator_products();
      out["steps_peak_rss_mb"] = hwm_mb();  // the steps' own peak (reset before them), rank 0
      out["steps_peak_rss_mb_all_ranks"] = group.sum(hwm_mb());
    }
    if (group.writer()) std::cout << out.dump() << std::endl;
    return 0;
  } catch (const NumericalError& e) {  // a backend that does not converge is a result, not a crash
    nlohmann::json out;
    out["state"] = state;
    out["backend"] = backend;
    out["error"] = e.what();
    std::cout << out.dump() << std::endl;
    return 3;
  } catch (const InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 3;
  }
}
