#include "app/packing_stage.hpp"

#include <sstream>

#include "app/format.hpp"
#include "app/runner.hpp"
#include "parallel/partition.hpp"

namespace sinter {

std::string composition_lines(const CaseSettings& cs, const PackingSums& sums) {
  std::ostringstream os;
  std::size_t q = 0;
  for (const Layer& layer : cs.layers) {
    double layer_volume = 0.0;
    for (std::size_t k = 0; k < layer.species.size(); ++k) layer_volume += sums.species_volume.at(q + k);
    for (const Species& sp : layer.species) {
      os << "\n  layer \"" << layer.name << "\", species \"" << sp.name << "\": " << sums.species_particles.at(q)
         << " particles, volume fraction " << fmt("%.4f", sums.species_volume[q] / layer_volume) << " (requested "
         << fmt("%.4f", sp.volume_fraction) << ")";
      ++q;
    }
  }
  return os.str();
}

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
    os << composition_lines(cs, sum);
    *summary = os.str();
  }
  return s;
}

SnapshotMeta green_meta(const Sample& s, const PackingSums& sums, const std::string& hash) {
  SnapshotMeta meta;
  meta.stage = snapshot_stage(StageKind::Packing);
  meta.case_hash = hash;
  meta.label = "green packing";
  meta.porosity = 1.0 - sums.volume / (s.box.lx * s.box.ly * s.box.top_z);
  meta.kept_mean_radius = sums.kept_mean_radius();
  return meta;
}

void PackingStage::run(RunState& st, Runner& runner) {
  const CaseSettings& cs = runner.settings();
  std::string summary;
  PackingSums sums;
  st.s = pack_stage(cs, &summary, runner.group(), &sums, share_);
  runner.say(summary);
  if (st.s.share.active && !standalone_)
    runner.say(cs.packing.placement == Placement::Tiled
                   ? "distributed state: each process placed and relaxed its own tiles and holds its share of the green state"
                   : "distributed state: every process placed the whole sample ([packing] placement = \"sequential\"), "
                     "then relaxed its own particles and holds its share of the green state");
  st.net = ContactNetwork{};
  st.mats = cs.materials;
  st.meta = green_meta(st.s, sums, case_hash(cs.file));
  runner.write(file_, st.ref());
  if (standalone_) runner.say("green snapshot: " + file_.string());
  runner.analyze(file_, st.ref());
}

}  // namespace sinter
