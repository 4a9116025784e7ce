#pragma once
// Helpers shared by the tests: small packed samples and their sintering start states.
#include <string>

#include "app/pipeline.hpp"
#include "io/case_file.hpp"
#include "solvers/green_packing.hpp"
#include "solvers/quasi_static_sintering.hpp"

namespace sinter::test {

/// A two-material (65/35) monomodal powder layer of 0.5 µm ± 5 % particles.
inline MaterialTable two_materials() {
  MaterialTable m;
  m.items.push_back({"NiO", Phase::Electronic, 6670.0});
  m.items.push_back({"YSZ", Phase::Ionic, 5900.0});
  return m;
}

/// NiO (electronic), YSZ (ionic) and a pore former (fugitive), material indices 0, 1, 2.
inline MaterialTable materials_with_pore_former() {
  MaterialTable m = two_materials();
  m.items.push_back({"PF", Phase::Fugitive, 1000.0});
  return m;
}

inline Layer nio_ysz_layer() {
  Layer l;
  Species a;
  a.name = "NiO";
  a.material = 0;
  a.diameter = 0.5e-6;
  a.spread = 0.05;
  a.volume_fraction = 0.65;
  Species b = a;
  b.name = "YSZ";
  b.material = 1;
  b.volume_fraction = 0.35;
  l.species = {a, b};
  return l;
}

/// Packs n particles in a box of lateral size lateral (m) at porosity 0.5.
inline Sample packed(long n, double lateral, std::uint64_t seed = 3, PackingReport* rep = nullptr) {
  PackingSettings ps;
  ps.lx = ps.ly = lateral;
  ps.n_particles = n;
  ps.seed = seed;
  return pack_layer(nio_ysz_layer(), two_materials(), ps, rep);
}

/// Free lateral surfaces, top plate, initial bonds (as prepare_sintering does).
inline void to_sintering(Sample& s, ContactNetwork& net, SinteringStepper& st, TopMode top = TopMode::Plate) {
  s.box.periodic_xy = false;
  s.box.top = top;
  net.clear();
  st.update_contacts(s, net);
}

/// A packed sample switched to sintering, with a default implicit stepper (CHOLMOD), after `steps`
/// sintering steps.
struct SinteringStart {
  Sample s;
  ContactNetwork net;
  SinteringLaw law{SinteringParams{}};
  QuasiStaticSinterer q{law, StepControl{}, make_linear_solver(SolverOptions{})};
  SinteringStart(long n, double lateral, int steps) : s(packed(n, lateral)) {
    to_sintering(s, net, q);
    for (int k = 0; k < steps; ++k) q.step(s, net, 0.0);
  }
};

/// Path of a file in the source tree's cases/ folder.
inline std::string case_path(const std::string& name) { return std::string(SINTER_SOURCE_DIR) + "/cases/" + name; }

}  // namespace sinter::test
