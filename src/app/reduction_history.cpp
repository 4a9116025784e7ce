#include "app/reduction_history.hpp"

namespace sinter {

HistoryColumns reduction_columns(const ReductionFrame& f) {
  HistoryColumns c;
  const IncrementRecord& r = f.rec;
  const MicrostructureReport& rep = f.rep;
  const ReductionCounts& n = f.counts;
  c.add("increment", [&f] { return f.increment; });
  c.add("volume_loss", [&r] { return r.volume_loss; });
  c.add("radius_factor", [&r] { return r.radius_factor; });
  c.add("porosity", [&rep] { return rep.porosity; });
  c.add("e8_porosity", [&f] { return e8_porosity(f.before.porosity, f.rec.volume_loss, f.phi); });
  c.add("height_m", [&rep] { return rep.height; });
  c.add("extent_x_m", [&rep] { return rep.extent_x; });
  c.add("extent_y_m", [&rep] { return rep.extent_y; });
  c.add("shrink_z", [&f] { return f.shrink.z(); });
  c.add("shrink_x", [&f] { return f.shrink.x(); });
  c.add("shrink_y", [&f] { return f.shrink.y(); });
  c.add("height_shrink", [&f] { return 1.0 - f.rep.height / f.before.height; });
  c.add("extent_x_shrink", [&f] { return 1.0 - f.rep.extent_x / f.before.extent_x; });
  c.add("pore_surface_per_m", [&rep] { return rep.pore_surface; });
  c.add("tpb_total_per_m2", [&rep] { return rep.tpb_total; });
  c.add("tpb_active_per_m2", [&rep] { return rep.tpb_active; });
  c.add("mean_coordination", [&rep] { return rep.mean_coordination; });
  c.add("bonds", [&n] { return n.bonds; });
  c.add("bonds_lost", [&n] { return n.bonds_broken; });
  c.add("contacts_gained", [&n] { return n.contacts; });
  c.add("touching_contacts", [&n] { return n.touching; });
  c.add("loose", [&n] { return n.loose; });
  c.add("detached_clusters", [&n] { return n.detached_clusters; });
  c.add("newton_iterations", [&r] { return r.newton_iterations; });
  c.add("rounds", [&r] { return r.rounds; });
  c.add("cutbacks", [&r] { return r.cutbacks; });
  c.add("residual", [&r] { return r.residual; });
  c.add("factorizations", [&r] { return r.factorizations; });
  c.add("t_assembly_s", [&r] { return r.t_assembly; });
  c.add("t_solve_s", [&r] { return r.t_solve; });
  c.add("t_contacts_s", [&r] { return r.t_contacts; });
  c.add("t_analysis_s", [&f] { return f.t_analysis; });
  return c;
}

}  // namespace sinter
