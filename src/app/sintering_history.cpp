#include "app/sintering_history.hpp"

#include <string>

namespace sinter {

HistoryColumns sintering_columns(const CaseSettings& cs, const SinteringFrame& f) {
  HistoryColumns c;
  const StepRecord& r = f.rec;
  c.add("step", [&f] { return f.s->step; });
  c.add("time_s", [&f] { return f.s->time; });
  c.add("normalized_time", [&f] { return f.s->time / f.tau; });
  c.add("dt_s", [&r] { return r.dt; });
  c.add("porosity", [&f] { return f.lp.total; });
  c.add("mean_coordination", [&f] { return f.coordination; });
  c.add("contacts", [&f] { return f.contacts; });
  c.add("new_contacts", [&r] { return r.new_contacts; });
  c.add("top_z_m", [&f] { return f.s->box.top_z; });
  c.add("iterations", [&r] { return r.iterations; });
  c.add("factorizations", [&r] { return r.factorizations; });
  c.add("solves", [&r] { return r.solves; });
  c.add("error_ratio", [&r] { return r.error_ratio; });
  c.add("displacement_ratio", [&r] { return r.displacement_ratio; });
  c.add("residual", [&r] { return r.residual; });
  c.add("isolated", [&r] { return r.isolated; });
  c.add("floating_clusters", [&r] { return r.floating; });
  c.add("t_contacts_s", [&r] { return r.t_contacts; });
  c.add("t_assembly_s", [&r] { return r.t_assembly; });
  c.add("t_solve_s", [&r] { return r.t_solve; });
  c.add("t_porosity_s", [&f] { return f.t_porosity; });
  const std::size_t n_layers = cs.layers.size();
  if (n_layers > 1) {
    for (std::size_t l = 0; l < n_layers; ++l)
      c.add("porosity_" + cs.layers[l].name, [&f, l] { return f.lp.layer[l]; });
    for (std::size_t k = 0; k + 1 < n_layers; ++k)
      c.add("interface_" + std::to_string(k) + "_m", [&f, k] { return f.lp.interfaces[k]; });
  }
  c.add("porosity_volumes", [&f] { return f.lp.total_volumes; });  // from the particles' volumes
  if (n_layers > 1)
    for (std::size_t l = 0; l < n_layers; ++l)
      c.add("porosity_volumes_" + cs.layers[l].name, [&f, l] { return f.lp.layer_volumes[l]; });
  return c;
}

}  // namespace sinter
