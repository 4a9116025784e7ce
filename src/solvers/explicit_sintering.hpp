#pragma once
/// Explicit reference integrator of the same physics (damped, mass-scaled, as classic DEM codes):
/// m dv/dt = Σ contact forces (E2, E3) − damping·m·v, semi-implicit Euler at a fraction of the
/// stability limit. Used for verification and speed comparison only; not the default.
#include <Eigen/Core>
#include <vector>

#include "assembly/contact_detection.hpp"
#include "models/materials.hpp"
#include "solvers/sintering_stepper.hpp"

namespace sinter {

/// Explicit stepper; one call of step() runs as many stable substeps as the accuracy-limited macro
/// step (same StepControl as the implicit stepper) needs, so both produce histories at like times.
class ExplicitSinterer final : public SinteringStepper {
 public:
  ExplicitSinterer(const SinteringLaws& law, const StepControl& ctl, const MaterialTable& mats,
                   double mass_scaling, double safety, double damping);
  int update_contacts(const Sample& s, ContactNetwork& net) override;
  StepRecord step(Sample& s, ContactNetwork& net, double dt_cap) override;
  double dt_next() const override { return dt_next_; }
  void set_dt_next(double dt) override { dt_next_ = dt; }
  std::string describe() const override { return "explicit (mass-scaled) reference"; }
  /// Total substeps so far.
  long substeps() const { return substeps_; }

 private:
  double forces(const Sample& s, const ContactNetwork& net);  // returns the stable dt
  SinteringLaws law_;
  StepControl ctl_;
  MaterialTable mats_;
  double mass_scaling_, safety_, damping_;
  ContactDetector det_;
  Eigen::VectorXd v_, f_, mass_, stiff_;
  std::vector<double> a2_, h_;
  double dt_next_ = 0.0;
  long substeps_ = 0;
};

}  // namespace sinter
