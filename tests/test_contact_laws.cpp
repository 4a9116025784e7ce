// The contact-law concept (models/contact_law.hpp), its registry, and the law added through the
// recipe: Frenkel viscous sintering, checked against its closed form x²/R² = 3γs t/(2 η_v R).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include <filesystem>
#include <fstream>

#include "io/case_file.hpp"
#include "models/elastic_bond.hpp"
#include "models/law_registry.hpp"
#include "models/repulsion_law.hpp"
#include "solvers/explicit_sintering.hpp"
#include "solvers/quasi_static_sintering.hpp"
#include "pair_samples.hpp"

using namespace sinter;

namespace {

constexpr double R = 0.25e-6;
constexpr double kViscosity = 1e8;  // Pa s, a soda-lime glass near its softening point

SinteringParams frenkel_params(double viscosity = kViscosity) {
  SinteringParams p;
  p.law = "frenkel";
  p.viscosity = viscosity;
  return p;
}

// Two spheres of materials m0, m1 along x touching with indentation h0, far from every plane.
Sample two_spheres(double h0, int m0 = 0, int m1 = 0) { return test::two_spheres(R, h0, m0, m1); }
Sample sphere_on_plane(double h0) { return test::sphere_on_plane(R, h0); }

// Sinters s to t_end with the implicit stepper; returns the bond radius squared of its one contact.
double sinter_to(Sample& s, const SinteringLaws& laws, double t_end, double fixed_dt = 0.0) {
  StepControl ctl;
  ctl.fixed_dt = fixed_dt;
  SolverOptions so;
  QuasiStaticSinterer q(laws, ctl, make_linear_solver(so));
  ContactNetwork net;
  q.update_contacts(s, net);
  EXPECT_EQ(net.size(), 1u);
  while (s.time < t_end * (1 - 1e-14)) q.step(s, net, t_end - s.time);
  EXPECT_EQ(net.size(), 1u);
  return net.a2[0];
}

double indentation(const Sample& s) {
  if (s.p.size() == 2) return 2 * R - (s.p.x[1] - s.p.x[0]).norm();
  return R - s.p.x[0].z();
}

}  // namespace

TEST(ContactLaws, RegistryListsTheLawsAndRejectsOthers) {
  const std::vector<std::string> keys = sintering_law_keywords();
  ASSERT_EQ(keys.size(), sintering_law_registry().size());
  EXPECT_EQ(keys.front(), "bouvard-mcmeeking");  // the default comes first
  EXPECT_EQ(SinteringParams{}.law, keys.front());
  EXPECT_NE(std::find(keys.begin(), keys.end(), "frenkel"), keys.end());
  SinteringParams bad;
  bad.law = "no-such-law";
  EXPECT_THROW(SinteringLaws{bad}, InputError);
  EXPECT_THROW(SinteringLaws{frenkel_params(0.0)}, InputError);  // Frenkel needs a viscosity
  SinteringLaws laws{frenkel_params()};
  EXPECT_EQ(laws.keyword(), "frenkel");
  EXPECT_THROW(laws.set_pair(0, 1, SinteringParams{}), InputError);  // one law per run
}

TEST(ContactLaws, SinteringLawRespondsWithE2E3AndE7) {
  const SinteringLaw law{SinteringParams{}};
  const double db = law.delta_b(), g = law.params().gamma_s, eta = law.params().eta_particle;
  ContactInput in;
  in.n = Vec3(0, 0.6, 0.8);
  in.r_star = R / 2;
  in.a2 = 1e-3 * R * R;
  const ContactResponse r = law.respond(in);
  const double c_n = M_PI * in.a2 * in.a2 / (8 * db), c_t = eta * M_PI * in.a2 * in.r_star * in.r_star / (2 * db);
  EXPECT_NEAR(in.n.dot(r.C * in.n) / c_n, 1.0, 1e-12);                 // E7 normal block
  EXPECT_NEAR(Vec3(1, 0, 0).dot(r.C * Vec3(1, 0, 0)) / c_t, 1.0, 1e-12);  // and tangential
  EXPECT_NEAR(r.f.dot(in.n) / (2.25 * M_PI * in.r_star * g), 1.0, 1e-12);  // E2 pull
  EXPECT_DOUBLE_EQ(law.grow(in, 1e-3 * R), in.a2 + 4 * in.r_star * 1e-3 * R);  // E4
  EXPECT_DOUBLE_EQ(law.grow(in, -1e-3 * R), in.a2);                          // never shrinks
}

TEST(ContactLaws, ElasticLawsAnswerAsTheirClosedForms) {
  ElasticParams p;
  p.youngs_modulus = 2e9;
  const ElasticBondLaw bond(p);
  ElasticBondInput in;
  in.a = 0.1 * R;
  in.length = 2 * R;
  in.n0 = Vec3(1, 0, 0);
  in.d = Vec3(2 * R * (1 + 1e-4), 0, 0);  // pure stretch
  const ContactResponse r = bond.respond(in);
  const double kn = p.youngs_modulus * M_PI * in.a * in.a / in.length;
  EXPECT_NEAR(r.f.x() / (kn * 2e-4 * R), 1.0, 1e-9);  // pulls i towards j
  EXPECT_NEAR(r.C(0, 0) / kn, 1.0, 1e-12);
  const HertzLaw hertz(hertz_modulus(p, p));
  ContactInput c;
  c.n = Vec3(0, 0, 1);
  c.r_star = R / 2;
  c.h = 1e-3 * R;
  const double e_star = 1 / (2 * (1 - 0.09) / p.youngs_modulus);
  const ContactResponse h = hertz.respond(c);
  EXPECT_NEAR(-h.f.z() / (4.0 / 3.0 * e_star * std::sqrt(c.r_star) * std::pow(c.h, 1.5)), 1.0, 1e-12);
  c.h = -c.h;
  EXPECT_EQ(hertz.respond(c).f.norm(), 0.0);  // unilateral
  RepulsionLaw rep{RepulsionParams{}};
  RepulsionInput ri;
  ri.r_star = R;
  ri.h = 0.02 * R;  // an overlap bonds the pair: F/k = h − h_eq (pushes i away)
  EXPECT_NEAR(-rep.respond(ri).f.z() / ((0.02 - 0.005) * R), 1.0, 1e-12);
  ri.h = -0.01 * R;  // a gap within the break gap: a bonded pair is pulled back, an unbonded one is free
  ri.bonded = true;
  EXPECT_NEAR(-rep.respond(ri).f.z() / ((-0.01 - 0.005) * R), 1.0, 1e-12);
  ri.bonded = false;
  EXPECT_EQ(rep.respond(ri).f.norm(), 0.0);
  ri.h = -0.06 * R;  // beyond the break gap the bond is lost
  ri.bonded = true;
  EXPECT_FALSE(rep.bonded_after(ri.h, ri.r_star, ri.bonded));
}

TEST(ContactLaws, FrenkelPairFollowsItsClosedForm) {
  // From a = 0 (h0 → 0): x²/R² = 3γs t/(2 η_v R); from a Coble start a² = 4R*h0 the same increment.
  const double h0 = 1e-4 * R, rs = R / 2, g = SinteringParams{}.gamma_s;
  const double t_end = 0.3 * R * kViscosity / g;  // the neck grows to x ≈ 0.67 R
  Sample s = two_spheres(h0);
  const double a2 = sinter_to(s, SinteringLaws{frenkel_params()}, t_end);
  const double x2 = 4 * rs * h0 + 3 * g * R * t_end / (2 * kViscosity);
  EXPECT_GT(x2 / (4 * rs * h0), 100.0);  // a real neck growth
  EXPECT_NEAR(a2 / x2, 1.0, 1e-9);
  EXPECT_NEAR(indentation(s) / (h0 + 3 * g * t_end / (4 * kViscosity)), 1.0, 1e-9);
}

TEST(ContactLaws, FrenkelSphereOnPlaneAndFixedStepsAgree) {
  const double h0 = 1e-4 * R, g = SinteringParams{}.gamma_s;
  const double t_end = 0.1 * R * kViscosity / g;
  Sample s = sphere_on_plane(h0);
  const double a2 = sinter_to(s, SinteringLaws{frenkel_params()}, t_end);
  EXPECT_NEAR(a2 / (4 * R * h0 + 3 * g * R * t_end / kViscosity), 1.0, 1e-9);  // R* = R
  Sample f = two_spheres(h0);
  const double a2_fixed = sinter_to(f, SinteringLaws{frenkel_params()}, t_end, t_end / 7);
  EXPECT_NEAR(a2_fixed / (4 * (R / 2) * h0 + 3 * g * R * t_end / (2 * kViscosity)), 1.0, 1e-9);
}

TEST(ContactLaws, FrenkelPairTableReplacesOnePair) {
  // Materials 0 and 1: the pair (0, 1) has a ten times lower viscosity, so its neck grows ten times faster.
  const double h0 = 1e-4 * R, g = SinteringParams{}.gamma_s;
  const double t_end = 0.05 * R * kViscosity / g;
  SinteringLaws laws{frenkel_params()};
  laws.set_pair(0, 1, frenkel_params(0.1 * kViscosity));
  Sample s = two_spheres(h0, 0, 1);
  const double a2 = sinter_to(s, laws, t_end);
  EXPECT_NEAR(a2 / (2 * R * h0 + 3 * g * R * t_end / (2 * 0.1 * kViscosity)), 1.0, 1e-9);
}

TEST(ContactLaws, ExplicitStepperRunsTheFrenkelLaw) {
  const double h0 = 1e-4 * R, g = SinteringParams{}.gamma_s;
  const double t_end = 0.02 * R * kViscosity / g;
  Sample s = two_spheres(h0);
  MaterialTable mats;
  mats.items.push_back(Material{"glass", Phase::Inert, 2500.0, {}});
  StepControl ctl;
  ExplicitSinterer ex(SinteringLaws{frenkel_params()}, ctl, mats, 1e14, 0.5, 0.0);
  ContactNetwork net;
  ex.update_contacts(s, net);
  while (s.time < t_end * (1 - 1e-12)) ex.step(s, net, t_end - s.time);
  // A damped explicit integrator only approaches the quasi-static velocity: a looser check.
  EXPECT_NEAR(net.a2[0] / (2 * R * h0 + 3 * g * R * t_end / (2 * kViscosity)), 1.0, 2e-2);
}

namespace {
// A small case whose [sintering] table ends with `extra` lines; returns its path.
std::string write_case(const std::string& name, const std::string& extra) {
  std::filesystem::create_directories(SINTER_TEST_TMP);
  const std::string path = std::string(SINTER_TEST_TMP) + "/" + name + ".toml";
  std::ofstream(path) << R"([case]
name = "glass"
seed = 1

[[materials]]
name = "glass"
phase = "inert"

[[species]]
material = "glass"
diameter = 0.5e-6
spread = 0.05
volume_fraction = 1.0

[box]
lateral_size = 3e-6
particles = 200

[sintering]
stops = [0.45]
)" << extra << "\n";
  return path;
}
}  // namespace

TEST(ContactLaws, CaseFileSelectsTheLawByKeyword) {
  EXPECT_EQ(load_case(write_case("default", "")).sintering.law, "bouvard-mcmeeking");
  const CaseSettings cs = load_case(write_case("frenkel", "law = \"frenkel\"\nviscosity = 1e8"));
  EXPECT_EQ(cs.sintering.law, "frenkel");
  EXPECT_EQ(cs.sintering.viscosity, 1e8);
  try {  // no viscosity: the error names the file, the line and the key
    load_case(write_case("frenkel_bad", "law = \"frenkel\""));
    ADD_FAILURE() << "a Frenkel law without viscosity was accepted";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("frenkel_bad.toml"), std::string::npos) << what;
    EXPECT_NE(what.find("law"), std::string::npos) << what;
    EXPECT_NE(what.find("viscosity"), std::string::npos) << what;
  }
  EXPECT_THROW(load_case(write_case("unknown", "law = \"no-such-law\"")), InputError);
}
