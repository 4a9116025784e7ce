// Malformed case files stop before any work with a message naming the file, line and key.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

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
