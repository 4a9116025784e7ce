#pragma once
/// What the stages of a run (packing → burn-out → sintering → reduction) share: their names, the
/// state they pass on, and the interface the runner drives them through.
#include <string>

#include "assembly/contact_network.hpp"
#include "core/sample.hpp"
#include "io/snapshot.hpp"
#include "models/materials.hpp"

namespace sinter {

class Runner;

/// The stages of a run, in the order they run.
enum class StageKind { Packing, BurnOut, Sintering, Reduction };

/// The stage's name in the log and the docs ("packing", "burn-out", "sintering", "reduction").
const char* stage_name(StageKind k);

/// The `stage` attribute of a snapshot written after stage k: "green" after packing, "sintering"
/// after burn-out and sintering, "reduction".
const char* snapshot_stage(StageKind k);

/// The stage that wrote a snapshot, from its `stage` attribute (a green state: Packing); throws
/// InputError for an unknown one.
StageKind stage_of(const SnapshotMeta& meta);

/// A state as it is written and analysed, held elsewhere (a stage's own copy, a reducer's sample).
struct StateRef {
  const Sample& s;
  const ContactNetwork& net;
  const MaterialTable& mats;
  const SnapshotMeta& meta;
};

/// What one stage hands the next: the sample, its contacts, its materials and the metadata its
/// snapshots carry.
struct RunState {
  Sample s;
  ContactNetwork net;
  MaterialTable mats;
  SnapshotMeta meta;
  StateRef ref() const { return {s, net, mats, meta}; }
};

/// A stage advances a run's state (its settings given at construction); the runner it is given
/// writes snapshots, checkpoints, history and log for it, so that no stage has file logic.
class Stage {
 public:
  virtual ~Stage() = default;
  virtual StageKind kind() const = 0;
  /// Advances st to the stage's end (collective on the run's processes).
  virtual void run(RunState& st, Runner& runner) = 0;
};

}  // namespace sinter
