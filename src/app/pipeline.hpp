#pragma once
/// The stages of a run (pack → burn-out → sinter), each a function from a state and its settings
/// to a new state, plus the drivers behind the command-line subcommands.
#include <memory>
#include <string>

#include "assembly/contact_network.hpp"
#include "io/case_file.hpp"
#include "core/process_group.hpp"
#include "solvers/green_packing.hpp"
#include "solvers/sintering_stepper.hpp"
#include "solvers/state_check.hpp"

namespace sinter {

/// How a run reports progress.
struct RunOptions {
  bool resume = false;
  bool quiet = false;
  std::string output_override;  ///< replaces the case's output directory if not empty
  bool analyze = true;          ///< analyse every snapshot written (records, tables, analysis.csv)
  bool figures = false;         ///< also draw figures (the command line turns this on)
  FaultInjection fault;         ///< test-only: a numerical fault to trigger (SINTER_INJECT_FAULT)
  double memory_limit = -1.0;   ///< bytes a run may need: < 0 the machine's memory, 0 no check
  /// The processes of a distributed run (mpirun): every rank runs the pipeline, on its share of the
  /// state (docs/method.md "Distributed runs"); rank 0 alone prints and writes the files other than
  /// snapshots.
  ProcessGroup group;
};

/// Stage 1: green packing of the case's layers (periodic x/y), before pore-former removal, split
/// over the group's processes (collective), the result the serial one, in its spatial order
/// (spatial_order): the whole sample on every rank, or, with `share` on several processes, this
/// rank's share of it (Sample::share: its particles of that order, no ghosts; no rank holds the
/// whole). `sums`: the packing's (what green_meta and prepare_sintering need to compute as one
/// process does on the whole).
Sample pack_stage(const CaseSettings& cs, std::string* summary, const ProcessGroup& group = ProcessGroup(),
                  PackingSums* sums = nullptr, bool share = false);

/// Stage 2: removes pore formers, replaces periodic x/y by free lateral surfaces (dropping contacts
/// across the former boundary), sets the top mode and finds the initial bonds. A share of a green
/// state (pack_stage with sums; collective, the stepper implicit) becomes the share of the prepared
/// whole, bit for bit: its particles go to their owners in the spatial order of the sample without
/// pore formers (cells of 2 × kept_mean_radius, the packing's exact mean radius of those), which
/// fetch their ghosts and find the initial bonds of their own particles.
void prepare_sintering(Sample& s, ContactNetwork& net, const CaseSettings& cs, SinteringStepper& stepper,
                       const ProcessGroup& group = ProcessGroup(), double kept_mean_radius = 0.0);

/// Creates the stepper the case asks for (implicit with its solver backend, or explicit); the
/// implicit one splits its systems over the group's processes.
std::unique_ptr<SinteringStepper> make_stepper(const CaseSettings& cs, const ProcessGroup& group = ProcessGroup());

/// The sintering laws of a case: the reference set plus its [[sintering.pairs]].
SinteringLaws make_sintering_laws(const CaseSettings& cs);

/// `sinter run`: packing, sintering to every stop, snapshots, history and log in the output folder.
int run_case(const CaseSettings& cs, const RunOptions& opt);

/// `sinter pack`: writes the green snapshot only.
int pack_case(const CaseSettings& cs, const RunOptions& opt, const std::string& out_file);

/// `sinter sinter`: sinters from a snapshot (green or a stop) to the case's stops.
int sinter_case(const CaseSettings& cs, const RunOptions& opt, const std::string& from);

/// `sinter reduce`: reduces one sintered snapshot as the case's [reduction] table says (SPEC §6);
/// writes OUTPUT/reduction_STEM/ (or --output): history.csv with one row per increment, log.txt,
/// and snapshots with their analyses at the record volume losses.
int reduce_case(const CaseSettings& cs, const RunOptions& opt, const std::string& from);

}  // namespace sinter
