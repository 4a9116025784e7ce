// sinter: packs powders, sinters them with the implicit quasi-static DEM method, writes snapshots.
// Usage: sinter --help; sinter run CASE_DIR [--resume] [-- PETSC_OPTIONS...]
#include <CLI/CLI.hpp>

#include <cstdio>
#include <string>
#include <vector>

#include "app/pipeline.hpp"
#include "core/error.hpp"
#include "solvers/petsc_solver.hpp"

using namespace sinter;

int main(int argc, char** argv) {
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
  app.footer("PETSc options (backend = petsc) go after \"--\", e.g. sinter run cases/nio-ysz --backend petsc -- "
             "-ksp_type cg -pc_type gamg -ksp_monitor; PETSC_OPTIONS is read too.\nExit codes: 0 ok, 2 bad input, "
             "3 numerical failure, 4 file error.");
  RunOptions opt;
  std::string case_dir, from, out_file, backend;
  auto common = [&](CLI::App* sc) {
    sc->add_option("case", case_dir, "case directory (with case.toml) or case file")->required();
    sc->add_option("--output", opt.output_override, "output folder (default: the case's output.directory)");
    sc->add_option("--backend", backend, "override solver.backend: cholmod, petsc or eigen-cg");
    sc->add_flag("--quiet,-q", opt.quiet, "no progress output (the log file is still written)");
  };
  CLI::App* run = app.add_subcommand("run", "whole pipeline: pack, sinter to every stop, write snapshots");
  common(run);
  run->add_flag("--resume", opt.resume, "continue from the newest snapshot in the output folder");
  CLI::App* pack = app.add_subcommand("pack", "green packing only; writes the green snapshot");
  common(pack);
  pack->add_option("--to", out_file, "snapshot file to write (default: OUTPUT/snapshots/000_green.h5)");
  CLI::App* sint = app.add_subcommand("sinter", "sinter from a snapshot (green or a stop) to the case's stops");
  common(sint);
  sint->add_option("--from", from, "snapshot to start from")->required();

  try {
    app.parse(cli_argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    CaseSettings cs = load_case(case_dir);
    if (!backend.empty()) {
      SINTER_VERIFY(backend == "cholmod" || backend == "petsc" || backend == "eigen-cg", InputError,
                    "--backend: unknown backend \"" << backend << "\" (expected cholmod, petsc or eigen-cg)");
      cs.solver.backend = backend;
    }
    std::unique_ptr<PetscEnvironment> petsc;
    if (cs.solver.backend == "petsc" || !petsc_args.empty()) petsc = std::make_unique<PetscEnvironment>(petsc_args);
    if (!petsc_args.empty() && cs.solver.backend != "petsc")
      std::fprintf(stderr, "warning: PETSc options given but the backend is %s; they are ignored\n",
                   cs.solver.backend.c_str());
    int rc = 0;
    if (run->parsed()) rc = run_case(cs, opt);
    else if (pack->parsed()) rc = pack_case(cs, opt, out_file);
    else rc = sinter_case(cs, opt, from);
    if (petsc && cs.solver.backend == "petsc")
      for (const auto& o : unused_petsc_options())
        std::fprintf(stderr, "warning: PETSc option %s was never used (misspelt?)\n", o.c_str());
    return rc;
  } catch (const InputError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  } catch (const NumericalError& e) {
    std::fprintf(stderr, "numerical failure: %s\n", e.what());
    return 3;
  } catch (const IoError& e) {
    std::fprintf(stderr, "file error: %s\n", e.what());
    return 4;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "internal error: %s\n", e.what());
    return 1;
  }
}
