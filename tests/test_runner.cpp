// The runner's parts: history columns declared once (header and row from one declaration, in the
// format the history has always had), stop criteria (landing, step caps, progress, unreachable
// stops against numbers worked out by hand), and the analysis of a state in memory, which must
// write the same record as the analysis of the snapshot written from it.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "app/analyze.hpp"
#include "app/reduction_history.hpp"
#include "app/sintering_history.hpp"
#include "app/stop_criteria.hpp"
#include "io/history.hpp"
#include "io/snapshot.hpp"
#include "test_support.hpp"

using namespace sinter;
namespace fs = std::filesystem;

namespace {
std::string printed(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

std::string file_text(const fs::path& p) {
  std::ifstream in(p);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}
}  // namespace

TEST(Runner, HistoryHeaderAndRowComeFromOneDeclaration) {
  long step = 7;
  double t = 1.0 / 3.0;
  int n = -2;
  HistoryColumns c;
  c.add("step", [&] { return step; });
  c.add("time_s", [&] { return t; });
  c.add("count", [&] { return n; });
  EXPECT_EQ(c.header(), "step,time_s,count");
  // Integers as integers, doubles with 10 significant digits (printf's %.10g).
  EXPECT_EQ(c.row(), "7," + printed("%.10g", 1.0 / 3.0) + ",-2");
  step = 8;
  t = 2.5e-7;
  EXPECT_EQ(c.row(), "8," + printed("%.10g", 2.5e-7) + ",-2");  // values are read at each row
}

TEST(Runner, SinteringAndReductionHeadersAreTheDocumentedOnes) {
  // The headers that scripts and tests read by name, written out in full.
  CaseSettings cs;
  cs.layers.resize(1);
  SinteringFrame f;
  EXPECT_EQ(sintering_columns(cs, f).header(),
            "step,time_s,normalized_time,dt_s,porosity,mean_coordination,contacts,new_contacts,top_z_m,iterations,"
            "factorizations,solves,error_ratio,displacement_ratio,residual,isolated,floating_clusters,t_contacts_s,"
            "t_assembly_s,t_solve_s,t_porosity_s,porosity_volumes");
  cs.layers.resize(2);
  cs.layers[0].name = "anode";
  cs.layers[1].name = "cathode";
  const std::string layered = sintering_columns(cs, f).header();
  EXPECT_NE(layered.find(",t_porosity_s,porosity_anode,porosity_cathode,interface_0_m,porosity_volumes,"
                         "porosity_volumes_anode,porosity_volumes_cathode"),
            std::string::npos)
      << layered;
  ReductionFrame r;
  EXPECT_EQ(reduction_columns(r).header(),
            "increment,volume_loss,radius_factor,porosity,e8_porosity,height_m,extent_x_m,extent_y_m,shrink_z,shrink_x,"
            "shrink_y,height_shrink,extent_x_shrink,pore_surface_per_m,tpb_total_per_m2,tpb_active_per_m2,"
            "mean_coordination,bonds,bonds_lost,contacts_gained,touching_contacts,loose,detached_clusters,"
            "newton_iterations,rounds,cutbacks,residual,factorizations,t_assembly_s,t_solve_s,t_contacts_s,"
            "t_analysis_s");
}

TEST(Runner, PorosityStopLandsCapsAndGivesUp) {
  Sample s;
  s.time = 100.0;
  s.step = 12;
  const PorosityStop stop(0.40, "porosity");
  StopView now{&s, 50.0, 0.45, 1e-4};
  EXPECT_FALSE(stop.reached(now));
  // The step that lands on the target at the current rate, 5 % beyond: 1.05 · 0.05 / 1e-4 s.
  EXPECT_NEAR(stop.step_cap(now), 525.0, 1e-9);
  now.porosity = 0.40009;  // within the landing tolerance 1e-4
  EXPECT_TRUE(stop.reached(now));
  now.porosity = 0.4002;
  EXPECT_FALSE(stop.reached(now));
  now.porosity_rate = 0.0;  // no rate yet: no bound
  EXPECT_EQ(stop.step_cap(now), 0.0);
  const StopView start{&s, 50.0, 0.50, 0.0};
  now.porosity = 0.45;
  EXPECT_NEAR(stop.progress(start, now), 0.5, 1e-12);  // half way from 0.50 to 0.40
  // The densest state was 0.43 at step 9, t = 25 s (t/τ 0.5); 0.4399 is within 0.01 of it, 0.4402 not.
  const DensestState d{0.43, 9, 25.0};
  now.porosity = 0.4399;
  EXPECT_EQ(stop.unreachable(now, d), "");
  now.porosity = 0.4402;
  EXPECT_EQ(stop.unreachable(now, d),
            "(porosity 0.4) cannot be reached: the porosity passed its minimum 0.4300 at step 9 (t/tau 0.5) and has "
            "risen to 0.4402 at step 12");
}

TEST(Runner, TimeStopLandsAndCaps) {
  Sample s;
  s.time = 30.0;
  const TimeStop stop(2.0);  // t/τ = 2 with τ = 20 s: 40 s
  const StopView now{&s, 20.0, 0.4, 0.0};
  EXPECT_FALSE(stop.reached(now));
  EXPECT_NEAR(stop.step_cap(now), 10.0, 1e-12);
  EXPECT_NEAR(stop.progress(now, now), 0.75, 1e-12);
  s.time = 40.0 * (1 - 1e-13);  // within the relative landing tolerance 1e-12
  EXPECT_TRUE(stop.reached(now));
  EXPECT_EQ(stop.unreachable(now, DensestState{}), "");
}

TEST(Runner, CaseStopsFollowTheCase) {
  CaseSettings cs;
  cs.layers.resize(2);
  cs.layers[1].name = "top";
  cs.stop_layer = 1;
  cs.stop_on_particle_volumes = true;
  const PorosityMeasure m = porosity_measure(cs);
  EXPECT_EQ(m.name, "porosity of layer top (particle volumes)");
  LayeredPorosity lp;
  lp.total = 0.5;
  lp.total_volumes = 0.45;
  lp.layer = {0.4, 0.3};
  lp.layer_volumes = {0.35, 0.25};
  EXPECT_EQ(m.of(lp), 0.25);
  cs.stop_porosities = {0.45, 0.40};
  EXPECT_EQ(sintering_stops(cs, m).size(), 2u);
  cs.stop_porosities.clear();
  cs.stop_times = {1.0, 2.0, 3.0};
  EXPECT_EQ(sintering_stops(cs, m).size(), 3u);
}

TEST(Runner, StateInMemoryHasTheRecordOfItsSnapshot) {
  test::SinteringStart st(300, 2.0e-6, 3);
  const fs::path dir = fs::path(SINTER_TEST_TMP) / "runner_in_memory";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const MaterialTable mats = test::two_materials();
  SnapshotMeta meta;
  meta.stage = "sintering";
  meta.label = "stop 1";
  meta.tau = 1e4;
  const fs::path file = dir / "001_stop.h5";
  write_snapshot(file.string(), st.s, st.net, mats, meta);
  AnalyzeOptions a;
  a.figures = false;
  a.quiet = true;
  analyze_snapshot(file.string(), a);
  const std::string from_file = file_text(dir / "001_stop.analysis.json");
  const std::string section_from_file = file_text(dir / "001_stop.section.csv");
  ASSERT_FALSE(from_file.empty());
  fs::remove(dir / "001_stop.analysis.json");
  analyze_state(file.string(), {st.s, st.net, mats, meta}, a);
  EXPECT_EQ(file_text(dir / "001_stop.analysis.json"), from_file);
  EXPECT_EQ(file_text(dir / "001_stop.section.csv"), section_from_file);
}
