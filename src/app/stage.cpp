#include "app/stage.hpp"

#include "core/error.hpp"

namespace sinter {

const char* stage_name(StageKind k) {
  switch (k) {
    case StageKind::Packing: return "packing";
    case StageKind::BurnOut: return "burn-out";
    case StageKind::Sintering: return "sintering";
    case StageKind::Reduction: return "reduction";
  }
  return "?";
}

const char* snapshot_stage(StageKind k) {
  switch (k) {
    case StageKind::Packing: return "green";
    case StageKind::BurnOut:
    case StageKind::Sintering: return "sintering";
    case StageKind::Reduction: return "reduction";
  }
  return "?";
}

StageKind stage_of(const SnapshotMeta& meta) {
  if (meta.stage == snapshot_stage(StageKind::Packing)) return StageKind::Packing;
  if (meta.stage == snapshot_stage(StageKind::Sintering)) return StageKind::Sintering;
  SINTER_VERIFY(meta.stage == snapshot_stage(StageKind::Reduction), InputError,
                "unknown snapshot stage \"" << meta.stage << "\"");
  return StageKind::Reduction;
}

}  // namespace sinter
