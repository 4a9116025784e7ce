#include "app/burn_out_stage.hpp"

#include "app/runner.hpp"
#include "core/error.hpp"
#include "parallel/partition.hpp"
#include "solvers/green_packing.hpp"

namespace sinter {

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
    SINTER_VERIFY(stepper.splits_state() && kept_mean_radius > 0, std::logic_error,
                  "prepare_sintering: a share needs the implicit stepper");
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
  if (s.share.active) complete_share(s, net, group, stepper.ghost_halo(s));
  stepper.update_contacts(s, net);
  if (s.share.active) sort_contacts_globally(s, net);  // the order of a share made from the whole
}

void BurnOutStage::run(RunState& st, Runner& runner) {
  prepare_sintering(st.s, st.net, cs_, stepper_, runner.group(), st.meta.kept_mean_radius);
  st.meta.stage = snapshot_stage(StageKind::Sintering);
  st.meta.kept_mean_radius = 0.0;  // a green state's
  st.meta.stops_done = 0;
  st.meta.eps_rate = 0.0;
}

}  // namespace sinter
