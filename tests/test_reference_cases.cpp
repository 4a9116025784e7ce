// The small variants of the reference electrodes (cases/*-small) run from green to their last stop;
// their final figures match values recorded at commit time (docs/reference-electrodes.md), within
// the tolerances stated there: 2 % for t/τ, coordination, pore surface and shrinkage, 3 % for the
// total TPB, 10 % for the active TPB (it hinges on which clusters percolate).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

#include "app/pipeline.hpp"
#include "io/case_file.hpp"

using namespace sinter;
namespace fs = std::filesystem;

namespace {

/// Every row of a CSV file, as column name -> number (cells that are not numbers left out).
std::vector<std::map<std::string, double>> rows(const std::string& file) {
  std::ifstream in(file);
  std::string header, line;
  std::getline(in, header);
  std::vector<std::map<std::string, double>> out;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::map<std::string, double> row;
    std::istringstream h(header), r(line);
    std::string name, cell;
    while (std::getline(h, name, ',') && std::getline(r, cell, ','))
      if (!cell.empty() && (std::isdigit(static_cast<unsigned char>(cell[0])) || cell[0] == '-')) row[name] = std::stod(cell);
    out.push_back(std::move(row));
  }
  return out;
}

/// The last row of a CSV file as name → value.
std::map<std::string, double> last_row(const std::string& file) {
  const auto all = rows(file);
  return all.empty() ? std::map<std::string, double>{} : all.back();
}

struct Reference {
  const char* name;
  double t_tau, porosity, coordination, surface, tpb, tpb_active, shrink_z;
};

// Recorded with the default settings (commit of this file); SI units (1/m, 1/m^2).
const Reference kRefs[] = {
    {"nio-ysz-small", 0.000931033371, 0.350146, 5.61117788, 4914825.39, 1.22783601e13, 7.61416619e11, 0.0982066717},
    {"nio-ysz-35-small", 0.000931033371, 0.350146, 5.61117788, 4914825.39, 1.24649091e13, 1.82913501e12, 0.0982066717},
    {"nio-ysz-pf-small", 0.00145613567, 0.349942, 7.30792138, 3458306.22, 1.65395816e13, 4.76893813e12, 0.104480512},
    {"nio-ysz-pf-35-small", 0.00145613567, 0.349942, 7.30792138, 3458306.22, 1.67380351e13, 1.05524013e13, 0.104480512},
    {"lsm-ysz-pf-small", 0.000629298929, 0.418621, 6.33192686, 2964944.87, 4.39486378e12, 3.69109607e12, 0.0539125742},
};

void PrintTo(const Reference& r, std::ostream* os) { *os << r.name; }

class ReferenceCase : public ::testing::TestWithParam<Reference> {};

}  // namespace

TEST_P(ReferenceCase, FinalFiguresMatchTheRecord) {
  const Reference& ref = GetParam();
  const fs::path out = fs::path(SINTER_TEST_TMP) / (std::string("ref_") + ref.name);
  fs::remove_all(out);
  RunOptions opt;
  opt.quiet = true;
  opt.output_override = out.string();
  ASSERT_EQ(run_case(load_case(std::string(SINTER_SOURCE_DIR) + "/cases/" + ref.name), opt), 0);
  auto row = last_row((out / "analysis.csv").string());
  auto rel = [](double a, double b) { return std::abs(a / b - 1.0); };
  EXPECT_LT(rel(row["normalized_time"], ref.t_tau), 0.02);
  EXPECT_NEAR(row["porosity"], ref.porosity, 2e-3);
  EXPECT_LT(rel(row["mean_coordination"], ref.coordination), 0.02);
  EXPECT_LT(rel(row["pore_surface_per_m"], ref.surface), 0.02);
  EXPECT_LT(rel(row["shrink_z"], ref.shrink_z), 0.02);
  EXPECT_LT(rel(row["tpb_total_per_m2"], ref.tpb), 0.03);
  EXPECT_LT(rel(row["tpb_active_per_m2"], ref.tpb_active), 0.10);
  if (std::string(ref.name) == "lsm-ysz-pf-small") {
    auto h = last_row((out / "history.csv").string());
    EXPECT_NEAR(h["porosity_active"], 0.40, 1e-3);  // the stop refers to the active layer
    EXPECT_NEAR(h["porosity_collector"], 0.4479, 0.01);
  }
  fs::remove_all(out);
}

// Stops on the porosity from the particles' volumes (stop_porosity = "particle-volumes"): the run
// stops when that porosity of the active layer reaches the stop, not earlier, while the union of the
// spheres, which loses the lens of every bond, is still higher there.
TEST(ReferenceCases, StopsOnTheParticlesVolumes) {
  CaseSettings cs = load_case(std::string(SINTER_SOURCE_DIR) + "/cases/lsm-ysz-pf-small");
  ASSERT_EQ(cs.stop_porosities.back(), 0.40);
  cs.stop_on_particle_volumes = true;
  const fs::path out = fs::path(SINTER_TEST_TMP) / "ref_particle_volumes";
  fs::remove_all(out);
  RunOptions opt;
  opt.quiet = true;
  opt.output_override = out.string();
  ASSERT_EQ(run_case(cs, opt), 0);
  const std::vector<std::map<std::string, double>> h = rows((out / "history.csv").string());
  ASSERT_GT(h.size(), 3u);
  const auto& last = h.back();
  const auto& before = h[h.size() - 2];
  EXPECT_NEAR(last.at("porosity_volumes_active"), 0.40, 1e-3);
  EXPECT_LE(last.at("porosity_volumes_active"), 0.40 + 1e-4);
  EXPECT_GT(before.at("porosity_volumes_active"), 0.40 + 1e-4);
  EXPECT_GT(last.at("porosity_active"), 0.40 + 5e-3);
  // The whole sample's and the collector's columns are there and ordered as the layers densify.
  EXPECT_LT(last.at("porosity_volumes"), h.front().at("porosity_volumes"));
  EXPECT_LT(last.at("porosity_volumes_collector"), h.front().at("porosity_volumes_collector"));
  fs::remove_all(out);
}

INSTANTIATE_TEST_SUITE_P(Small, ReferenceCase, ::testing::ValuesIn(kRefs),
                         [](const ::testing::TestParamInfo<Reference>& i) {
                           std::string n = i.param.name;
                           for (char& c : n)
                             if (c == '-') c = '_';
                           return n;
                         });
