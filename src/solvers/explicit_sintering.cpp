#include "solvers/explicit_sintering.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "core/error.hpp"

namespace sinter {

ExplicitSinterer::ExplicitSinterer(const SinteringLaws& law, const StepControl& ctl, const MaterialTable& mats,
                                   double mass_scaling, double safety, double damping)
    : law_(law), ctl_(ctl), mats_(mats), mass_scaling_(mass_scaling), safety_(safety), damping_(damping) {
  SINTER_VERIFY(mass_scaling > 0 && safety > 0 && safety <= 1 && damping >= 0, InputError,
                "explicit integrator: mass_scaling > 0, 0 < safety <= 1, damping >= 0 required");
}

int ExplicitSinterer::update_contacts(const Sample& s, ContactNetwork& net) {
  return form_new_bonds(s, net, det_, ctl_.initial_bond);
}

double ExplicitSinterer::forces(const Sample& s, const ContactNetwork& net) {
  const int n = int(s.p.size());
  f_.setZero(3 * (n + 1));
  stiff_.setZero(n + 1);
  law_.visit([&](const auto& table) {
    for (std::size_t c = 0; c < net.size(); ++c) {
      const ContactGeometry g = contact_geometry(s, net, c);
      const ContactResponse r = law_of(table, s, net, c).respond(law_input(net, c, g, net.a2[c], 0.0));
      const int i = net.i[c];
      const int j = net.kind[c] == ContactKind::Pair ? net.j[c] : net.kind[c] == ContactKind::Top ? n : -1;
      Vec3 vj = Vec3::Zero();
      if (net.kind[c] == ContactKind::Pair) vj = v_.segment<3>(3 * j);
      else if (j == n) vj = Vec3(0, 0, v_[3 * n + 2]);
      const Vec3 fi = r.C * (vj - v_.segment<3>(3 * i)) + r.f;
      f_.segment<3>(3 * i) += fi;
      stiff_[i] += r.bound;
      if (j >= 0) {
        f_.segment<3>(3 * j) -= fi;
        stiff_[j] += r.bound;
      }
    }
  });
  f_[3 * n] = f_[3 * n + 1] = 0.0;  // the plate moves along z only
  double dt = 1e300;
  for (int a = 0; a <= n; ++a)
    if (stiff_[a] > 0) dt = std::min(dt, safety_ * mass_[a] / stiff_[a]);
  return dt;
}

StepRecord ExplicitSinterer::step(Sample& s, ContactNetwork& net, double dt_cap) {
  auto t0 = std::chrono::steady_clock::now();
  StepRecord rec;
  const int n = int(s.p.size());
  rec.new_contacts = update_contacts(s, net);
  if (mass_.size() != n + 1) {
    mass_.resize(n + 1);
    double msum = 0;
    for (int a = 0; a < n; ++a) {
      mass_[a] = mass_scaling_ * mats_.items[std::size_t(s.p.material[a])].density * 4.0 / 3.0 * M_PI *
                 std::pow(s.p.radius[a], 3);
      msum += mass_[a];
    }
    mass_[n] = msum / std::max(1, n) * 10.0;  // plate: ten mean particles
    v_.setZero(3 * (n + 1));
  }
  // Macro step from the current velocity field, with the implicit stepper's accuracy rule.
  double macro = ctl_.fixed_dt > 0 ? ctl_.fixed_dt : 0.0;
  if (macro == 0.0) {
    const bool moving = v_.lpNorm<Eigen::Infinity>() > 0;
    macro = moving ? accuracy_dt(s, net, law_, v_, ctl_, dt_next_) : (dt_next_ > 0 ? dt_next_ : 0.0);
  }
  if (dt_cap > 0) macro = macro > 0 ? std::min(macro, dt_cap) : dt_cap;
  double done = 0.0;
  int sub = 0;
  while (done < macro * (1 - 1e-12)) {
    const double dt_stable = forces(s, net);
    double dt = std::min(dt_stable, macro - done);
    if (macro == 0.0) dt = dt_stable;  // first call at rest: one stable substep
    for (int a = 0; a <= n; ++a) {
      const double m = mass_[a];
      for (int d = 0; d < 3; ++d) {
        double& v = v_[3 * a + d];
        v = (v + dt * f_[3 * a + d] / m) / (1.0 + dt * damping_);
      }
    }
    if (s.box.top != TopMode::Plate) v_.segment<3>(3 * n).setZero();
    v_[3 * n] = v_[3 * n + 1] = 0.0;
    move_geometry(s, net, law_, v_, dt, a2_, h_);
    net.a2.swap(a2_);
    net.h.swap(h_);
    done += dt;
    ++sub;
    if (macro == 0.0) break;
  }
  substeps_ += sub;
  s.time += done;
  ++s.step;
  rec.dt = done;
  rec.iterations = sub;
  dt_next_ = ctl_.growth * std::max(done, 1e-300);
  rec.t_solve = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return rec;
}

}  // namespace sinter
