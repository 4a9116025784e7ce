#include "solvers/state_check.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "assembly/block_system.hpp"
#include "parallel/partition.hpp"

namespace sinter {

DomainBounds stage_domain(const Sample& s) {
  const double m = 0.5 * std::max({s.box.lx, s.box.ly, s.box.top_z});
  DomainBounds d;
  d.lo = Vec3(-m, -m, s.box.bottom_free ? -m : 0.0);
  d.hi = Vec3(s.box.lx + m, s.box.ly + m, s.box.top == TopMode::Plate ? s.box.top_z : s.box.top_z + m);
  return d;
}

DomainBounds free_domain(const Sample& s, const ProcessGroup& group) {
  DomainBounds d{Vec3::Zero(), Vec3::Zero()};
  const bool share = !share_group(s, group).serial();
  const std::size_t own = std::size_t(owned_count(s));
  if (!share && own == 0) return d;
  const double inf = std::numeric_limits<double>::infinity();
  d.lo = Vec3::Constant(inf);
  d.hi = Vec3::Constant(-inf);
  for (std::size_t a = 0; a < own; ++a) {
    d.lo = d.lo.cwiseMin(s.p.x[a]);
    d.hi = d.hi.cwiseMax(s.p.x[a]);
  }
  if (share)
    for (int k = 0; k < 3; ++k) {
      d.lo[k] = -group.max(-d.lo[k]);
      d.hi[k] = group.max(d.hi[k]);
    }
  if (!(d.lo.array() <= d.hi.array()).all()) return DomainBounds{Vec3::Zero(), Vec3::Zero()};
  const double m = 0.5 * (d.hi - d.lo).maxCoeff() + s.max_radius();
  d.lo.array() -= m;
  d.hi.array() += m;
  return d;
}

namespace {
/// The local particle of global node `node` (−1: not held here; s.p.size(): the plate).
long local_of(const Sample& s, long node) {
  return s.share.active ? s.share.local_of(int(node), int(s.p.size())) : node;
}
}  // namespace

std::string describe_dof(const Sample& s, long dof) {
  std::ostringstream os;
  if (dof < 0) return "an unknown unknown";
  const long node = dof / 3, local = local_of(s, node);
  const char axis = "xyz"[dof % 3];
  if (local >= long(s.p.size())) os << "the top plate (" << axis << ")";
  else if (local < 0) os << "node " << node << " (" << axis << ", held by another process)";
  else os << "particle " << s.p.id[std::size_t(local)] << " (index " << node << ", " << axis << ")";
  return os.str();
}

std::int64_t particle_id(const Sample& s, long node) {
  const long local = local_of(s, node);
  return local >= 0 && local < long(s.p.size()) ? s.p.id[std::size_t(local)] : -1;  // -1: the plate (or not here)
}

namespace {
std::int64_t id_of(const Sample& s, long node) { return particle_id(s, node); }
std::string position(const Vec3& x) {
  std::ostringstream os;
  os.precision(6);
  os << "(" << x.x() << ", " << x.y() << ", " << x.z() << ") m";
  return os.str();
}
}  // namespace

void check_finite(const Sample& s, const Eigen::VectorXd& V, long step, const char* what, const char* stage) {
  for (Eigen::Index d = 0; d < V.size(); ++d)
    if (!std::isfinite(V[d])) {
      std::ostringstream os;
      const long node = long(d) / 3;  // local; the same as global in a whole sample
      const long gdof = s.share.active ? 3L * s.share.global_node(int(node), int(s.p.size())) + long(d) % 3 : long(d);
      os << stage << " " << step << ": the " << what << " of " << describe_dof(s, gdof) << " is " << V[d];
      std::vector<std::int64_t> ids;
      if (node < long(s.p.size())) ids.push_back(s.p.id[std::size_t(node)]);
      throw NumericalFault(FaultKind::NotFinite, step, ids, -1, os.str(), gdof);
    }
}

void check_in_domain(const Sample& s, const Eigen::VectorXd* V, double dt, const DomainBounds& d, long step,
                     const std::vector<Vec3>* from, const char* stage) {
  for (std::size_t a = 0; a < s.p.size(); ++a) {
    Vec3 x = s.p.x[a];
    if (V) x += dt * V->segment<3>(3 * Eigen::Index(a));
    const bool finite = x.allFinite();
    if (finite && (x.array() >= d.lo.array()).all() && (x.array() <= d.hi.array()).all()) continue;
    std::ostringstream os;
    os << stage << " " << step << ": particle " << s.p.id[a] << " (index " << a << ", radius " << s.p.radius[a]
       << " m) ";
    if (!finite) {
      os << "has a centre that is not finite: " << position(x);
      throw NumericalFault(FaultKind::NotFinite, step, {s.p.id[a]}, -1, os.str());
    }
    os << "left the domain: centre " << position(x) << " from " << position(from ? (*from)[a] : s.p.x[a]) << ", domain "
       << position(d.lo) << " to " << position(d.hi);
    throw NumericalFault(FaultKind::OutsideDomain, step, {s.p.id[a]}, -1, os.str());
  }
}

void check_on_every_rank(const ProcessGroup& group, long step, const std::function<void()>& check) {
  fail_together<NumericalError>(group, check, [step] {
    throw NumericalFault(FaultKind::NotFinite, step, {}, -1,
                         "step " + std::to_string(step) + ": a state check failed on another process (see its message)");
  });
}

void check_bond_radii(const Sample& s, const ContactNetwork& net, const std::vector<double>& a2, long step) {
  for (std::size_t c = 0; c < a2.size(); ++c) {
    if (std::isfinite(a2[c]) && a2[c] >= 0.0) continue;
    std::ostringstream os;
    std::vector<std::int64_t> ids{s.p.id[std::size_t(net.i[c])]};
    os << "step " << step << ": contact " << c << " between particle " << ids[0];
    if (net.j[c] >= 0) {
      ids.push_back(s.p.id[std::size_t(net.j[c])]);
      os << " and particle " << ids[1];
    } else {
      os << " and the " << (net.kind[c] == ContactKind::Bottom ? "bottom plane" : "top plate");
    }
    os << " has a bond radius squared of " << a2[c] << " m^2 (was " << net.a2[c] << ")";
    throw NumericalFault(FaultKind::BondRadius, step, ids, long(c), os.str());
  }
}

std::vector<std::int64_t> unsupported_particles(const Sample& s, const CsrMatrix& K, const BlockPattern& pattern,
                                                std::size_t limit) {
  std::vector<std::int64_t> ids;
  const int first = K.row0 / 3, nodes = K.rows() / 3;
  for (int a = first; a < first + nodes && ids.size() < limit; ++a) {
    const int p = pattern.offset(a, a), stride = pattern.row_stride(a);
    bool bad = false;
    for (int r = 0; r < 3; ++r) bad |= !(K.val[std::size_t(p + r * (stride + 1))] > 0.0);
    if (bad) ids.push_back(id_of(s, a));
  }
  return ids;
}

}  // namespace sinter
