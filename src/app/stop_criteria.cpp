#include "app/stop_criteria.hpp"

#include <algorithm>
#include <sstream>

#include "app/format.hpp"

namespace sinter {

namespace {
/// How far above its target a porosity stop counts as reached.
constexpr double kLandingTolerance = 1e-4;
/// How far the porosity may rise above its minimum before the remaining stops count as unreachable.
constexpr double kPorosityRise = 0.01;
}  // namespace

double PorosityMeasure::of(const LayeredPorosity& lp) const {
  if (layer >= 0) return (particle_volumes ? lp.layer_volumes : lp.layer)[std::size_t(layer)];
  return particle_volumes ? lp.total_volumes : lp.total;
}

PorosityMeasure porosity_measure(const CaseSettings& cs) {
  PorosityMeasure m;
  m.layer = cs.stop_layer;
  m.particle_volumes = cs.stop_on_particle_volumes;
  m.name = (m.layer >= 0 ? "porosity of layer " + cs.layers[std::size_t(m.layer)].name : std::string("porosity")) +
           (m.particle_volumes ? " (particle volumes)" : "");
  return m;
}

bool PorosityStop::reached(const StopView& now) const { return now.porosity <= target_ + kLandingTolerance; }

double PorosityStop::step_cap(const StopView& now) const {
  return now.porosity_rate > 0 ? 1.05 * (now.porosity - target_) / now.porosity_rate : 0.0;
}

double PorosityStop::progress(const StopView& start, const StopView& now) const {
  return (start.porosity - now.porosity) / std::max(1e-12, start.porosity - target_);
}

std::string PorosityStop::unreachable(const StopView& now, const DensestState& d) const {
  // Past its densest state the porosity rises again (the sample is at the end of what the model
  // describes: lateral surfaces pull in, overlaps grow without bound); a lower stop is unreachable.
  if (!(now.porosity > d.porosity + kPorosityRise)) return "";
  std::ostringstream os;
  os << "(" << measure_ << " " << target_ << ") cannot be reached: the " << measure_ << " passed its minimum "
     << fmt("%.4f", d.porosity) << " at step " << d.step << " (t/tau " << fmt("%.4g", d.time / now.tau)
     << ") and has risen to " << fmt("%.4f", now.porosity) << " at step " << now.sample->step;
  return os.str();
}

bool TimeStop::reached(const StopView& now) const { return now.time() >= t_ * now.tau * (1 - 1e-12); }

double TimeStop::step_cap(const StopView& now) const { return t_ * now.tau - now.time(); }

double TimeStop::progress(const StopView& start, const StopView& now) const {
  (void)start;
  return now.time() / (t_ * now.tau);
}

std::vector<std::unique_ptr<StopCriterion>> sintering_stops(const CaseSettings& cs, const PorosityMeasure& m) {
  std::vector<std::unique_ptr<StopCriterion>> stops;
  if (!cs.stop_porosities.empty())
    for (double e : cs.stop_porosities) stops.push_back(std::make_unique<PorosityStop>(e, m.name));
  else
    for (double t : cs.stop_times) stops.push_back(std::make_unique<TimeStop>(t));
  return stops;
}

}  // namespace sinter
