// Malformed case files stop before any work with a message naming the file, line and key.
#include <gtest/gtest.h>

#include <filesystem>
#include <cmath>
#include <fstream>
#include <sstream>
#include <vector>

#include "core/error.hpp"
#include "io/case_file.hpp"

using namespace sinter;
namespace fs = std::filesystem;

namespace {

const std::string kBase = R"([case]
name = "t"
seed = 1

[[materials]]
name = "NiO"
phase = "electronic"

[[materials]]
name = "YSZ"
phase = "ionic"

[[species]]
material = "NiO"
diameter = 0.5e-6
spread = 0.05
volume_fraction = 0.65

[[species]]
material = "YSZ"
diameter = 0.5e-6
spread = 0.05
volume_fraction = 0.35

[box]
lateral_size = 3e-6
particles = 500

[packing]
porosity = 0.5

[sintering]
temperature = 1623.0
stops = [0.45, 0.40]

[solver]
backend = "cholmod"
)";

std::string g_path;

// Writes the base case with `from` replaced by `to`; returns the 1-based line holding `marker`.
int write_case(const std::string& from, const std::string& to, const std::string& marker) {
  std::string text = kBase;
  if (!from.empty()) {
    const auto p = text.find(from);
    EXPECT_NE(p, std::string::npos) << from;
    text.replace(p, from.size(), to);
  }
  // One folder per test: ctest runs the tests of this file as parallel processes.
  const fs::path dir = fs::path(SINTER_TEST_TMP) /
                       ("casefile_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
  fs::create_directories(dir);
  g_path = (dir / "case.toml").string();
  std::ofstream(g_path) << text;
  if (marker.empty()) return 0;
  const auto p = text.find(marker);
  return 1 + int(std::count(text.begin(), text.begin() + long(p), '\n'));
}

std::string error_of() {
  try {
    load_case(fs::path(g_path).parent_path().string());
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

std::string at(int line) { return g_path + ":" + std::to_string(line) + ": "; }

}  // namespace

TEST(CaseFile, ValidCaseLoads) {
  write_case("", "", "");
  const CaseSettings cs = load_case(fs::path(g_path).parent_path().string());
  EXPECT_EQ(cs.materials.size(), 2u);
  EXPECT_EQ(cs.layers.at(0).species.size(), 2u);
  EXPECT_EQ(cs.layers.at(0).particles, 500);
  EXPECT_DOUBLE_EQ(cs.packing.lx, 3e-6);
  EXPECT_EQ(cs.stop_porosities.size(), 2u);
  EXPECT_EQ(cs.solver.backend, "cholmod");
  EXPECT_EQ(cs.solver.near_null_space, "translations");
  EXPECT_TRUE(cs.solver.petsc_lagged);
  EXPECT_DOUBLE_EQ(cs.solver.pc_setup_iterations, 50.0);
  EXPECT_TRUE(cs.solver.matrix_free);
  EXPECT_EQ(cs.packing.placement, Placement::Sequential);
}

TEST(CaseFile, ShippedCasesLoad) {
  int n = 0;
  for (const auto& d : std::filesystem::directory_iterator(std::string(SINTER_SOURCE_DIR) + "/cases")) {
    if (!std::filesystem::exists(d.path() / "case.toml")) continue;
    EXPECT_NO_THROW(load_case(d.path().string())) << d.path();
    ++n;
  }
  EXPECT_GE(n, 11);  // nio-ysz, small, the four other reference electrodes and the five small variants
}

struct Bad {
  std::string from, to, marker, message;
};

TEST(CaseFile, MalformedInputsGiveExactErrors) {
  const std::vector<Bad> cases = {
      {"porosity = 0.5", "porosty = 0.5", "porosty", "unknown key 'packing.porosty'"},
      {"porosity = 0.5", "porosity = \"half\"", "porosity = \"", "key 'packing.porosity': expected a number, got string"},
      {"diameter = 0.5e-6\nspread = 0.05\nvolume_fraction = 0.65", "spread = 0.05\nvolume_fraction = 0.65",
       "[[species]]", "key 'species[0].diameter': missing required value"},
      {"diameter = 0.5e-6", "diameter = -0.5e-6", "diameter = -", "key 'species[0].diameter': must be > 0, got -5e-07"},
      {"volume_fraction = 0.35", "volume_fraction = 0.30", "volume_fraction = 0.65",
       "key 'species[0].volume_fraction': species volume fractions must sum to 1, got 0.95"},
      {"porosity = 0.5", "porosity = 0.2", "porosity = 0.2",
       "key 'packing.porosity': green porosity must be in (0.26, 0.95) (a sphere packing cannot be denser), got 0.2"},
      {"stops = [0.45, 0.40]", "stops = [0.40, 0.45]", "stops", "key 'sintering.stops': stop porosities must be strictly decreasing"},
      {"stops = [0.45, 0.40]", "stops = [0.55]", "stops",
       "key 'sintering.stops': stop porosity 0.55 must be in (0, green porosity 0.5)"},
      {"backend = \"cholmod\"", "backend = \"mumps\"", "backend",
       "key 'solver.backend': \"mumps\" is not one of: cholmod, petsc, eigen-cg"},
      {"backend = \"cholmod\"", "backend = \"petsc\"\npetsc_options = \"ksp_type cg\"", "petsc_options",
       "key 'solver.petsc_options': \"ksp_type\" is not a PETSc option (options start with '-')"},
      {"material = \"YSZ\"", "material = \"LSM\"", "material = \"LSM\"",
       "key 'species[1].material': unknown material \"LSM\" (declare it in [[materials]])"},
      {"particles = 500", "particles = 500\ngreen_height = 1e-5", "green_height",
       "key 'box.green_height': give exactly one of 'particles' and 'green_height'"},
      {"lateral_size = 3e-6\n", "", "[box]", "key 'box.lateral_size': missing required value"},
      {"[solver]", "[sinter]\nx = 1\n[solver]", "[sinter]", "unknown key 'sinter'"},
      {"stops = [0.45, 0.40]", "stops = [0.45]\nstop_times = [1e-4]", "stop_times",
       "key 'sintering.stop_times': give either 'stops' (porosities) or 'stop_times', not both"},
      {"temperature = 1623.0", "temperature = -5.0", "temperature", "key 'sintering.temperature': must be > 0, got -5"},
      {"phase = \"ionic\"", "phase = \"protonic\"", "protonic",
       "key 'materials[1].phase': \"protonic\" is not one of: electronic, ionic, fugitive, inert"},
      {"name = \"YSZ\"", "name = \"NiO\"", "name = \"NiO\"\nphase = \"ionic\"", "key 'materials[1].name': duplicate material \"NiO\""},
      {"particles = 500", "particles = 500.5", "particles", "key 'box.particles': expected an integer, got floating-point"},
      {"spread = 0.05\nvolume_fraction = 0.65", "spread = 1.5\nvolume_fraction = 0.65", "spread = 1.5",
       "key 'species[0].spread': uniform spread must be < 1 (relative half-width)"},
      {"[packing]", "[packing]\ninitial_porosity = 0.4", "initial_porosity",
       "key 'packing.initial_porosity': must be between packing.porosity and 1"},
      {"backend = \"cholmod\"", "backend = \"cholmod\"\ncholmod_ordering = \"colamd\"", "cholmod_ordering",
       "key 'solver.cholmod_ordering': \"colamd\" is not one of: node-metis, node-amd, metis, nesdis, amd"},
      {"stops = [0.45, 0.40]", "stops = [0.45, 0.40]\ndisplacement_slack = 0.5", "displacement_slack",
       "key 'sintering.displacement_slack': must be >= 1"},
      {"stops = [0.45, 0.40]", "stops = [0.45, 0.40]\ndisplacement = \"total\"", "displacement =",
       "key 'sintering.displacement': \"total\" is not one of: relative, absolute"},
      {"[solver]", "[reduction]\nmaterial = \"Ni\"\n[solver]", "material = \"Ni\"",
       "key 'reduction.material': unknown material \"Ni\" (declare it in [[materials]])"},
      {"[solver]", "[reduction]\nmaterial = \"NiO\"\nvolume_loss = 1.2\n[solver]", "volume_loss",
       "key 'reduction.volume_loss': must be in (0, 1), got 1.2"},
      {"[solver]", "[reduction]\nmaterial = \"NiO\"\nfrom_stops = [3]\n[solver]", "from_stops",
       "key 'reduction.from_stops': stop 3 is not one of the sintering stops 1..2"},
      {"[solver]", "[reduction]\nmaterial = \"NiO\"\nrecords = [0.3, 0.2]\n[solver]", "records",
       "key 'reduction.records': record volume losses must be increasing"},
      {"[solver]", "[solver]\nblas_threads = -1", "blas_threads", "key 'solver.blas_threads': must be in 0 … 256"},
      {"[solver]", "[reduction]\nmaterial = \"NiO\"\nlinear_rtol_max = 0.001\n[solver]", "linear_rtol_max",
       "key 'reduction.linear_rtol_max': must be in [linear_rtol, 1), got 0.001"},
      {"[solver]", "[solver]\nnear_null_space = \"rotations\"", "near_null_space",
       "key 'solver.near_null_space': \"rotations\" is not one of: rigid, translations"},
      {"[solver]", "[solver]\npetsc_reuse = \"always\"", "petsc_reuse",
       "key 'solver.petsc_reuse': \"always\" is not one of: fresh, lagged"},
      {"[solver]", "[solver]\nmatrix_free = 1", "matrix_free", "key 'solver.matrix_free': expected true or false"},
      {"[solver]", "[solver]\npc_setup_iterations = 0", "pc_setup_iterations",
       "key 'solver.pc_setup_iterations': must be > 0, got 0"},
      {"name = \"YSZ\"", "name = \"YSZ\"\nbond_strength = -1.0", "bond_strength",
       "key 'materials[1].bond_strength': must be > 0, got -1"},
      {"[packing]", "[packing]\nplacement = \"parallel\"", "placement",
       "key 'packing.placement': \"parallel\" is not one of: sequential, tiled"},
      {"stops = [0.45, 0.40]", "stops = [0.45, 0.40]\nstop_porosity = \"mass\"", "stop_porosity",
       "key 'sintering.stop_porosity': \"mass\" is not one of: union, particle-volumes"},
  };
  for (const Bad& b : cases) {
    const int line = write_case(b.from, b.to, b.marker);
    EXPECT_EQ(error_of(), at(line) + b.message) << "mutation: " << b.to;
  }
  EXPECT_GE(cases.size(), 15u);
}

TEST(CaseFile, SyntaxErrorNamesLineAndColumn) {
  const int line = write_case("seed = 1", "seed = = 1", "seed");
  const std::string e = error_of();
  EXPECT_EQ(e.rfind(g_path + ":" + std::to_string(line) + ":", 0), 0u) << e;
  EXPECT_NE(e.find("syntax error"), std::string::npos) << e;
}

TEST(CaseFile, MissingCaseIsReported) {
  EXPECT_THROW(load_case("/nonexistent/case"), InputError);
}

namespace {

/// The case's plausibility warnings after one mutation (the case must load).
std::vector<std::string> warnings_of() { return load_case(fs::path(g_path).parent_path().string()).warnings; }

}  // namespace

// Issue's example: 20 vol % of 10 µm pore formers in a 500-particle case get no particle.
TEST(CaseFile, SpeciesWithoutParticleIsRefusedWithTheCountItNeeds) {
  const int line = write_case("volume_fraction = 0.35\n",
                              "volume_fraction = 0.15\n\n[[species]]\nname = \"PF\"\nmaterial = \"pore\"\n"
                              "diameter = 10e-6\nvolume_fraction = 0.2\n",
                              "volume_fraction = 0.2");
  // The pore-former material, after the other two.
  std::string text;
  {
    std::ifstream in(g_path);
    text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  text.replace(text.find("[[species]]"), 0, "[[materials]]\nname = \"pore\"\nphase = \"fugitive\"\n\n");
  std::ofstream(g_path) << text;
  // Number shares from the volume fractions and the mean volumes: E[D^3] = d^3 (1 + s^2) for a uniform
  // spread s, d^3 for the single-size pore former.
  const double v_small = 0.5e-6 * 0.5e-6 * 0.5e-6 * (1 + 0.05 * 0.05), v_pf = 1e-15;
  const double w = 0.65 / v_small + 0.15 / v_small + 0.2 / v_pf, share = 0.2 / v_pf / w;
  EXPECT_LT(500 * share, 0.5);  // rounds to none
  const long need = long(std::ceil(1 / share));
  EXPECT_GT(need, 1000);
  std::ostringstream pct;
  pct << 100 * share;
  EXPECT_EQ(error_of(), at(line + 4) + "key 'species[2].volume_fraction': species \"PF\" would get no particle: it is " +
                            pct.str() + " % of the particles by number and layer \"layer\" has 500; it needs at least " +
                            std::to_string(need) + " particles");
  // With that many particles every species gets one (the box is then too small: the next check).
  text.replace(text.find("particles = 500"), 15, "particles = " + std::to_string(need));
  std::ofstream(g_path) << text;
  EXPECT_EQ(error_of().find("would get no particle"), std::string::npos) << error_of();
  // A layer sized by its green thickness: also the thickness that gives that many particles,
  // need / Σ(f_k / V_k) of solid, (1 − 0.2 fugitive) / ((1 − 0.5 porosity) · 9e-12 m²) thick.
  text.replace(text.find("particles = " + std::to_string(need)), 12 + std::to_string(need).size(), "green_height = 2e-6");
  std::ofstream(g_path) << text;
  const long in_layer = std::lround(0.5 * 9e-12 * 2e-6 / 0.8 * w / (M_PI / 6));
  std::ostringstream hs;
  hs << double(need) / (w / (M_PI / 6)) * 0.8 / (0.5 * 9e-12);
  EXPECT_EQ(error_of(), at(line + 4) + "key 'species[2].volume_fraction': species \"PF\" would get no particle: it is " +
                            pct.str() + " % of the particles by number and layer \"layer\" has " +
                            std::to_string(in_layer) + "; it needs at least " + std::to_string(need) +
                            " particles (a green thickness of at least " + hs.str() + " m)");
}

TEST(CaseFile, GeometryIsCheckedAtLoad) {
  int line = write_case("lateral_size = 3e-6", "lateral_size = 1e-6", "lateral_size");
  EXPECT_EQ(error_of(), at(line) + "key 'box.lateral_size': the box must be at least 3 largest-particle diameters "
                                   "wide: species \"NiO\" reaches 5.25e-07 m, so at least 1.575e-06 m, got 1e-06 m");
  // Two particles (one of each species) in a 3 µm box: a stack far thinner than one diameter.
  line = write_case("particles = 500", "particles = 2", "particles");
  const double v = M_PI / 6 * 0.125e-18 * (1 + 0.05 * 0.05), h = 2 * v / (0.5 * 9e-12);
  std::ostringstream hs;
  hs << h;
  EXPECT_EQ(error_of(), at(line) + "key 'box.particles': the green stack would be " + hs.str() +
                            " m high, less than one largest-particle diameter (5.25e-07 m, species \"NiO\")");
}

TEST(CaseFile, PlausibilityWarningsNameTheirKey) {
  struct Warn {
    std::string from, to, marker, message;
    std::size_t count = 1;  // warnings in all
  };
  const std::vector<Warn> cases = {
      {"diameter = 0.5e-6\nspread = 0.05\nvolume_fraction = 0.65\n\n[[species]]\nmaterial = \"YSZ\"\n"
       "diameter = 0.5e-6\nspread = 0.05\nvolume_fraction = 0.35\n\n[box]\nlateral_size = 3e-6",
       "diameter = 2e-3\nspread = 0.05\nvolume_fraction = 0.65\n\n[[species]]\nmaterial = \"YSZ\"\n"
       "diameter = 2e-3\nspread = 0.05\nvolume_fraction = 0.35\n\n[box]\nlateral_size = 1e-2",
       "diameter = 2e-3",
       "key 'species[0].diameter': warning: 0.002 m is outside 10 nm – 1 mm, the range of powders (a size in µm "
       "typed as metres?)", 3},  // also species[1].diameter and tau
      {"temperature = 1623.0", "temperature = 5000.0", "temperature",
       "key 'sintering.temperature': warning: 5000 K is outside 300 – 2500 K, the range of furnaces (a temperature in "
       "°C?)"},
      {"temperature = 1623.0", "temperature = 1623.0\ngamma_s = 50.0", "gamma_s",
       "key 'sintering.gamma_s': warning: 50 J/m^2 is outside 0.01 – 10 J/m^2, the range of surface energies"},
      {"diameter = 0.5e-6\nspread = 0.05", "distribution = \"lognormal\"\ndiameter = 0.5e-6\nspread = 1.2", "spread = 1.2",
       "key 'species[0].spread': warning: a lognormal spread of 1.2 without d_max: E[D^3] is e^(4.5 spread^2) = 651.971 "
       "times the median's cube, so a few particles take most of the volume; cut the tail with d_max"},
      {"phase = \"ionic\"", "phase = \"ionic\"\ndensity = 60.0", "density",
       "key 'materials[1].density': warning: 60 kg/m^3 is outside 100 – 25000 kg/m^3, the range of solids"},
      {"phase = \"ionic\"", "phase = \"ionic\"\nyoungs_modulus = 1e15", "youngs_modulus",
       "key 'materials[1].youngs_modulus': warning: 1e+15 Pa is outside 1 MPa – 2 TPa, the range of solids"},
  };
  for (const Warn& c : cases) {
    const int line = write_case(c.from, c.to, c.marker);
    const std::vector<std::string> w = warnings_of();
    ASSERT_EQ(w.size(), c.count) << c.to;
    EXPECT_EQ(w[0], at(line) + c.message);
    if (c.count == 3) {
      EXPECT_NE(w[1].find("key 'species[1].diameter': warning: 0.002 m is outside"), std::string::npos) << w[1];
      EXPECT_NE(w[2].find("key 'sintering.dbD0b': warning: the time scale tau"), std::string::npos) << w[2];
    }
  }
  // No warning for the base case.
  write_case("", "", "");
  EXPECT_TRUE(warnings_of().empty());
}

TEST(CaseFile, TimeScaleAboveAYearWarns) {
  // E1, E5 by hand: τ = R^4 / (Ω δbDb γs / (k T)) at the smallest species' radius, 0.25 µm.
  const int line = write_case("temperature = 1623.0", "temperature = 1623.0\ndbD0b = 1.3e-11", "dbD0b");
  const double kb = 1.380649e-23, rgas = 8.314462618, T = 1623.0, R = 0.25e-6;
  const double delta_b = 8.47e-30 * 1.3e-11 * std::exp(-475e3 / (rgas * T)) / (kb * T);
  const double tau = R * R * R * R / (delta_b * 1.1);
  ASSERT_GT(tau, 365.25 * 86400);
  const std::vector<std::string> w = warnings_of();
  ASSERT_EQ(w.size(), 1u);
  const std::string head = at(line) + "key 'sintering.dbD0b': warning: the time scale tau = ";
  ASSERT_EQ(w[0].rfind(head, 0), 0u) << w[0];
  EXPECT_NEAR(std::stod(w[0].substr(head.size())) / tau, 1.0, 1e-5);
  EXPECT_NE(w[0].find(" s at the smallest diameter (5e-07 m) is above a year"), std::string::npos) << w[0];
}

TEST(CaseFile, LognormalTruncationKeys) {
  int line = write_case("diameter = 0.5e-6", "diameter = 0.5e-6\nd_max = 1e-6", "d_max");
  EXPECT_EQ(error_of(), at(line) + "key 'species[0].d_max': only with distribution = \"lognormal\"");
  write_case("diameter = 0.5e-6\nspread = 0.05", "distribution = \"lognormal\"\ndiameter = 0.5e-6\nspread = 0.4\n"
             "d_min = 0.3e-6\nd_max = 1e-6", "");
  const Species sp = load_case(fs::path(g_path).parent_path().string()).layers.at(0).species.at(0);
  EXPECT_DOUBLE_EQ(sp.d_min, 0.3e-6);
  EXPECT_DOUBLE_EQ(sp.d_max, 1e-6);
  line = write_case("diameter = 0.5e-6\nspread = 0.05", "distribution = \"lognormal\"\ndiameter = 0.5e-6\n"
                    "spread = 0.1\nd_min = 1e-6", "d_min");
  // ln(2)/0.1 = 6.9 σ above the median: the window holds 2.6e-12 of the distribution.
  const std::string e = error_of();
  EXPECT_EQ(e.rfind(at(line) + "key 'species[0].d_min': [d_min, d_max] holds ", 0), 0u) << e;
  line = write_case("diameter = 0.5e-6\nspread = 0.05", "distribution = \"lognormal\"\ndiameter = 0.5e-6\n"
                    "spread = 0.4\nd_min = 1e-6\nd_max = 0.8e-6", "d_max");
  EXPECT_EQ(error_of(), at(line) + "key 'species[0].d_max': must be > d_min, got 8e-07");
}
