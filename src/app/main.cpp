// sinter: packs powders, sinters them with the implicit quasi-static DEM method, writes snapshots.
// Usage: sinter --help; sinter --version; sinter run CASE_DIR [--resume] [-- PETSC_OPTIONS...]
#include <CLI/CLI.hpp>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <initializer_list>
#include <string>
#include <vector>

#include "app/analyze.hpp"
#include "app/huge_pages.hpp"
#include "app/pipeline.hpp"
#include "app/provenance.hpp"
#include "io/snapshot.hpp"
#include "core/error.hpp"
#include "solvers/backend_registry.hpp"
#include "solvers/petsc_environment.hpp"

using namespace sinter;
namespace fs = std::filesystem;

namespace {

/// True when a launcher (mpirun, mpiexec, srun) started this process.
bool started_by_mpi_launcher() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK", "MPI_LOCALNRANKS"})
    if (std::getenv(v)) return true;
  return false;
}

/// What the launcher's environment says of this process before MPI is initialized: its rank (0 when
/// unknown or when no launcher started it).
int launcher_value(std::initializer_list<const char*> names, int fallback) {
  for (const char* v : names)
    if (const char* s = std::getenv(v)) return std::atoi(s);
  return fallback;
}
int launcher_rank() { return launcher_value({"OMPI_COMM_WORLD_RANK", "PMI_RANK", "PMIX_RANK"}, 0); }

/// Reports an error and ends the run with exit code rc. In a run on several processes every rank
/// must stop (the others may wait in a collective call): rank 0 prints, a failing other rank waits
/// a moment for rank 0 to do so and then prints its own message, and MPI_Abort ends them all.
int fail(const ProcessGroup& g, int rc, const char* what, const char* message) {
  if (g.serial()) {  // also before MPI is up (a bad case file under mpirun): rank 0 alone says it
    if (launcher_rank() == 0) std::fprintf(stderr, "%s: %s\n", what, message);
    return rc;
  }
  if (g.rank() != 0) sleep(2);
  if (g.rank() == 0) std::fprintf(stderr, "%s: %s\n", what, message);
  else std::fprintf(stderr, "[rank %d] %s: %s\n", g.rank(), what, message);
  std::fflush(stderr);
  MPI_Abort(g.comm(), rc);
  return rc;
}

/// The check of a numeric flag: a finite number at least `lo` (above it when `open`); CLI11 names
/// the flag in its message and the run ends with exit code 2.
CLI::Validator finite_from(double lo, bool open) {
  char bound[64];
  std::snprintf(bound, sizeof bound, "%s %g", open ? ">" : ">=", lo);
  const std::string want = bound;
  return CLI::Validator(
      [lo, open, want](std::string& text) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        if (text.empty() || end == text.c_str() || *end) return "\"" + text + "\" is not a number";
        if (!std::isfinite(v) || (open ? !(v > lo) : !(v >= lo)))
          return "must be a finite number " + want + ", got " + text;
        return std::string();
      },
      "NUMBER " + want);
}

/// Prints the case file's plausibility warnings on stderr (rank 0 of a launcher's processes).
void print_warnings(const CaseSettings& cs) {
  if (launcher_rank() != 0) return;
  for (const auto& w : cs.warnings) std::fprintf(stderr, "%s\n", w.c_str());
}

/// Flags of `sinter analyze` that override the case's [analysis] settings (negative = not given).
struct AnalyzeFlags {
  std::string path, case_dir, green, section, image_format, image_region;
  double voxels = -1, margin = -1, slab = -1, image_voxels = -1;
  bool image = false, level_set = false, no_figures = false, quiet = false;
};

/// Snapshots of a folder (sorted), skipping voxel images and temporary files.
std::vector<std::string> snapshots_in(const fs::path& dir) {
  std::vector<std::string> v;
  for (const auto& e : fs::directory_iterator(dir))
    if (is_snapshot_name(e.path().filename().string())) v.push_back(e.path().string());
  std::sort(v.begin(), v.end());
  return v;
}

int analyze_main(const AnalyzeFlags& f, const ProcessGroup& group) {
  AnalyzeOptions a;
  a.group = group;  // under mpirun the ranks share the measuring; rank 0 prints and writes
  fs::path target(f.path), snapshots_dir;
  std::vector<std::string> files;
  std::string case_dir = f.case_dir;
  if (fs::is_directory(target) && fs::exists(target / "case.toml") && case_dir.empty()) case_dir = target.string();
  if (!case_dir.empty()) {
    const CaseSettings cs = load_case(case_dir);
    print_warnings(cs);
    a.settings = cs.analysis;
    a.exports = cs.exports;
    if (fs::is_directory(target) && fs::exists(target / "case.toml")) target = cs.output_directory;
  }
  if (fs::is_regular_file(target)) {
    files.push_back(target.string());
  } else if (fs::is_directory(target)) {
    snapshots_dir = fs::is_directory(target / "snapshots") ? target / "snapshots" : target;
    files = snapshots_in(snapshots_dir);
    SINTER_VERIFY(!files.empty(), InputError, "no snapshots (NNN_*.h5) in " << snapshots_dir.string());
  } else {
    throw InputError(f.path + ": no such snapshot, run folder or case directory");
  }
  if (f.voxels > 0) a.settings.voxels_per_diameter = f.voxels;
  if (f.margin >= 0) a.settings.lateral_margin = f.margin;
  if (f.slab > 0) a.settings.slab_thickness = f.slab;
  if (f.image) a.exports.image = true;
  if (f.image_voxels > 0) a.exports.image_voxels_per_diameter = f.image_voxels;
  if (f.level_set) a.exports.level_set = true;
  if (!f.image_region.empty()) a.exports.image_whole_sample = f.image_region == "sample";
  if (!f.image_format.empty()) {
    a.exports.formats.hdf5 = f.image_format != "raw";
    a.exports.formats.raw = f.image_format != "hdf5";
  }
  if (!f.section.empty()) {
    const auto eq = f.section.find('=');
    SINTER_VERIFY(eq == 1 && (f.section[0] == 'x' || f.section[0] == 'y' || f.section[0] == 'z'), InputError,
                  "--section: expected AXIS=FRACTION, e.g. z=0.5 or x=0.3, got \"" << f.section << "\"");
    a.exports.section_axis = f.section[0];
    const std::string text = f.section.substr(2);
    char* end = nullptr;
    a.exports.section_position = std::strtod(text.c_str(), &end);
    SINTER_VERIFY(!text.empty() && end != text.c_str() && !*end, InputError,
                  "--section: \"" << text << "\" is not a number");
    SINTER_VERIFY(a.exports.section_position >= 0 && a.exports.section_position <= 1, InputError,
                  "--section: the position is a fraction of the sample extent, in [0, 1]");
  }
  a.green = f.green;
  a.figures = !f.no_figures && group.writer();
  const bool quiet = f.quiet || !group.writer();
  a.quiet = quiet;
  for (const auto& file : files) {
    const std::string table = analyze_snapshot(file, a);
    if (!quiet) std::printf("%s\n", table.c_str());
  }
  if (!snapshots_dir.empty() && group.writer()) {
    const fs::path csv = (snapshots_dir.filename() == "snapshots" ? snapshots_dir.parent_path() : snapshots_dir) / "analysis.csv";
    collect_run(snapshots_dir.string(), csv.string(), a);
    if (!quiet) std::printf("series of %zu snapshots: %s\n", files.size(), csv.string().c_str());
  }
  return 0;
}

/// The backends for --help: one line each from the registry, and where PETSc's options go.
std::string backends_footer() {
  std::string s = "Solver backends (--backend, [solver] backend):\n";
  std::string petsc_reader;
  for (const BackendEntry& e : backend_registry()) {
    char line[256];
    std::snprintf(line, sizeof line, "  %-10s %s\n", e.name, e.description);
    s += line;
    if (e.reads_petsc_options && petsc_reader.empty()) petsc_reader = e.name;
  }
  if (!petsc_reader.empty())
    s += "PETSc options (backend = " + petsc_reader + ") go after \"--\", e.g. sinter run cases/nio-ysz --backend " +
         petsc_reader + " -- -ksp_type cg -pc_type gamg -ksp_monitor; PETSC_OPTIONS is read too.\n";
  return s;
}

/// The backends that read the PETSc options database, from the registry ("petsc" or "a, b").
std::string petsc_reader_list() {
  std::string s;
  for (const BackendEntry& e : backend_registry())
    if (e.reads_petsc_options) s += (s.empty() ? "" : ", ") + std::string(e.name);
  return s.empty() ? "(none)" : s;
}

/// The subcommands and their options, as parsed.
struct Commands {
  CLI::App *run = nullptr, *pack = nullptr, *sint = nullptr, *red = nullptr, *an = nullptr;
  RunOptions opt;
  std::string case_dir, from, out_file, backend, reduce_from;
  double memory_limit_gb = -1.0;
  bool no_figures = false;
  AnalyzeFlags af;
};

/// Declares the subcommands run, pack, sinter, reduce (a case and its stages) on app.
void add_stage_commands(CLI::App& app, Commands& c) {
  auto common = [&](CLI::App* sc) {
    sc->add_option("case", c.case_dir, "case directory (with case.toml) or case file")->required();
    sc->add_option("--output", c.opt.output_override, "output folder (default: the case's output.directory)");
    sc->add_option("--backend", c.backend, "override solver.backend: " + backend_name_list());
    sc->add_flag("--quiet,-q", c.opt.quiet, "no progress output (the log file is still written)");
  };
  c.run = app.add_subcommand("run", "whole pipeline: pack, sinter to every stop, write snapshots");
  common(c.run);
  CLI::Option* resume = c.run->add_flag("--resume", c.opt.resume, "continue from the newest snapshot in the output folder");
  c.pack = app.add_subcommand("pack", "green packing only; writes the green snapshot");
  common(c.pack);
  c.pack->add_option("--to", c.out_file, "snapshot file to write (default: OUTPUT/snapshots/000_green.h5)");
  c.sint = app.add_subcommand("sinter", "sinter from a snapshot (green or a stop) to the case's stops");
  common(c.sint);
  c.sint->add_option("--from", c.from, "snapshot to start from")->required();
  c.red = app.add_subcommand("reduce", "reduce NiO to Ni from a sintered snapshot ([reduction] of the case)");
  common(c.red);
  c.red->add_option("snapshot", c.reduce_from, "sintered snapshot to reduce (e.g. OUTPUT/snapshots/003_stop.h5)")->required();
  for (CLI::App* sc : {c.run, c.pack, c.red}) {
    CLI::Option* o = sc->add_flag("--overwrite", c.opt.overwrite,
                                  "replace another run's results in the output folder (moved to OUTPUT/previous-run, "
                                  "deleted once the new run has its green state)");
    if (sc == c.run) o->excludes(resume);
  }
  for (CLI::App* sc : {c.run, c.pack, c.sint, c.red})
    sc->add_flag("--no-figures", c.no_figures, "do not draw PNG figures at the stops (records and tables are still written)");
  for (CLI::App* sc : {c.run, c.sint, c.red})
    sc->add_option("--memory-limit", c.memory_limit_gb,
                   "refuse to start when the memory estimate exceeds this many GB (default: the machine's memory; 0: no check)")
        ->check(finite_from(0.0, false));
}

/// Declares the subcommand analyze (snapshots, runs) on app.
void add_analyze_command(CLI::App& app, Commands& c) {
  AnalyzeFlags& af = c.af;
  CLI::App* an = c.an = app.add_subcommand("analyze", "characterize snapshots: porosity, pore surface, TPB, contacts, "
                                                      "percolation; records, tables, figures, voxel images");
  an->add_option("path", af.path, "snapshot file, run output folder, or case directory (all its snapshots)")->required();
  an->add_option("--case", af.case_dir, "case whose [analysis] settings apply (default: built-in defaults)");
  an->add_option("--green", af.green, "green snapshot for shrinkage and E11 (default: *_green.h5 beside it)");
  an->add_option("--voxels", af.voxels, "porosity grid, voxels per mean diameter (default 10)")
      ->check(finite_from(2.0, false));
  an->add_option("--margin", af.margin, "lateral measuring margin, largest-particle diameters (default 2)")
      ->check(finite_from(0.0, false));
  an->add_option("--slab", af.slab, "z-profile slab thickness, m (default: smallest species' diameter)")
      ->check(finite_from(0.0, true));
  an->add_option("--section", af.section, "section plane AXIS=FRACTION of the sample extent (default z=0.5)");
  an->add_flag("--image", af.image, "write the labelled voxel image (STEM.labels.h5/.xdmf, .raw/.mhd)");
  an->add_option("--image-voxels", af.image_voxels, "voxel image resolution, voxels per smallest diameter (default 20)")
      ->check(finite_from(2.0, false));
  an->add_option("--image-format", af.image_format, "hdf5, raw or both (default both)")
      ->check(CLI::IsMember({"hdf5", "raw", "both"}));
  an->add_option("--image-region", af.image_region, "measuring (default: the measuring region) or sample (all particles)")
      ->check(CLI::IsMember({"measuring", "sample"}));
  an->add_flag("--level-set", af.level_set, "also store the level-set function phi (float32) in the HDF5 image");
  an->add_flag("--no-figures", af.no_figures, "do not draw PNG figures");
  an->add_flag("--quiet,-q", af.quiet, "print nothing but errors");
}

/// Runs the parsed stage command (run, pack, sinter, reduce). Sets PETSc up (petsc) and the
/// process group (group) as the backend and the launcher ask, so that main reports errors on it.
int run_stage_command(Commands& c, const std::vector<std::string>& petsc_args, ProcessGroup& group,
                      std::unique_ptr<PetscEnvironment>& petsc) {
  RunOptions& opt = c.opt;
  opt.figures = !c.no_figures;
  opt.memory_limit = c.memory_limit_gb < 0 ? -1.0 : c.memory_limit_gb * 1e9;
  // Test-only hook (tests/fault_injection.sh): trigger a numerical fault on purpose.
  if (const char* f = std::getenv("SINTER_INJECT_FAULT")) opt.fault = parse_fault_injection(f, "SINTER_INJECT_FAULT");
  CaseSettings cs = load_case(c.case_dir);
  if (!c.backend.empty()) {
    SINTER_VERIFY(lookup_backend(c.backend), InputError,
                  "--backend: unknown backend \"" << c.backend << "\" (expected " << backend_name_list() << ")");
    cs.solver.backend = c.backend;
  }
  print_warnings(cs);
  if (c.opt.record && launcher_rank() == 0)
    for (const auto& w : cs.warnings) c.opt.record->keep(w);
  const BackendEntry& backend = find_backend(cs.solver.backend);
  SINTER_VERIFY(petsc_args.empty() || backend.reads_petsc_options, InputError,
                "PETSc options after \"--\" (" << petsc_args.front() << " ...) are read only by the backends "
                                                << petsc_reader_list() << "; the backend is " << cs.solver.backend
                                                << ": choose one of those (--backend) or drop the options");
  // Under mpirun, PETSc (and with it MPI) is initialized whatever the backend, so that the
  // processes know each other: a serial backend on several processes is then a clear error.
  if (backend.reads_petsc_options || !petsc_args.empty() || started_by_mpi_launcher())
    petsc = std::make_unique<PetscEnvironment>(petsc_args);
  if (petsc) group = ProcessGroup(MPI_COMM_WORLD);  // PETSc's world (PETSC_COMM_WORLD is MPI_COMM_WORLD here)
  if (!group.serial()) {
    if (!c.pack->parsed()) verify_backend_runs_on(cs.solver.backend, group.size());  // packing solves no system
    opt.group = group;
    if (!group.writer()) {  // rank 0 prints and writes; all ranks share the analysis
      opt.quiet = true;
      opt.figures = false;
    }
  }
  int rc = 0;
  if (c.run->parsed()) rc = run_case(cs, opt);
  else if (c.pack->parsed()) rc = pack_case(cs, opt, c.out_file);
  else if (c.red->parsed()) rc = reduce_case(cs, opt, c.reduce_from);
  else rc = sinter_case(cs, opt, c.from);
  if (petsc && backend.reads_petsc_options && group.writer())
    for (const auto& o : unused_petsc_options())
      opt.record->warn("PETSc option " + o + " was never used (misspelt?)");
  return rc;
}

}  // namespace

int main(int argc, char** argv) {
  restart_with_huge_pages(argv);  // once, before anything is allocated (app/huge_pages.hpp)
  // Everything after "--" is passed to PETSc's options database.
  std::vector<std::string> petsc_args;
  int cli_argc = argc;
  for (int k = 1; k < argc; ++k)
    if (std::string(argv[k]) == "--") {
      cli_argc = k;
      for (int q = k + 1; q < argc; ++q) petsc_args.emplace_back(argv[q]);
      break;
    }

  CLI::App app{"sinter: discrete element packing and implicit sintering of electrode powders"};
  app.require_subcommand(1);
  app.footer(backends_footer() +
             "Exit codes: 0 ok, 2 bad input, 3 numerical failure, 4 file error, 5 not enough memory.");
  app.set_version_flag("--version", version_line(), "print the version and the git commit it was built from");
  Commands c;
  RunRecord record(argc, argv, petsc_args);  // the head of every log and the warnings at its end
  c.opt.record = &record;
  add_stage_commands(app, c);
  add_analyze_command(app, c);
  try {
    app.parse(cli_argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  ProcessGroup group;  // this process alone, until a launcher says otherwise
  std::unique_ptr<PetscEnvironment> petsc;
  try {
    if (c.an->parsed()) {
      SINTER_VERIFY(petsc_args.empty(), InputError,
                    "PETSc options after \"--\" (" << petsc_args.front() << " ...): sinter analyze solves no system and reads none");
      if (started_by_mpi_launcher()) {  // the metrics measured by all processes
        petsc = std::make_unique<PetscEnvironment>(petsc_args);
        group = ProcessGroup(MPI_COMM_WORLD);
      }
      return analyze_main(c.af, group);
    }
    const int rc = run_stage_command(c, petsc_args, group, petsc);
    record.close_logs();
    return rc;
  } catch (const InputError& e) {
    record.close_logs();
    return fail(group, 2, "error", e.what());
  } catch (const NumericalError& e) {
    record.close_logs();
    return fail(group, 3, "numerical failure", e.what());
  } catch (const IoError& e) {
    record.close_logs();
    return fail(group, 4, "file error", e.what());
  } catch (const ResourceError& e) {
    record.close_logs();
    return fail(group, 5, "not enough memory", e.what());
  } catch (const std::exception& e) {
    record.close_logs();
    return fail(group, 1, "internal error", e.what());
  }
}
