// Pore formers, stacked layers, co-sintering and size scaling.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "analysis/microstructure.hpp"
#include "app/pipeline.hpp"
#include "core/error.hpp"
#include "io/case_file.hpp"
#include "io/snapshot.hpp"
#include "solvers/green_packing.hpp"

#include "test_support.hpp"

using namespace sinter;
namespace fs = std::filesystem;

namespace {

Species species(int mat, double d, double frac) {
  Species s;
  s.name = "s" + std::to_string(mat);
  s.material = mat;
  s.diameter = d;
  s.spread = 0.05;
  s.volume_fraction = frac;
  return s;
}

/// A layer of NiO/YSZ of diameter d with a pore-former share pf of diameter d_pf.
Layer layer_of(double d, double pf, double d_pf, long n) {
  Layer l;
  l.species.push_back(species(0, d, 0.6 * (1 - pf)));
  l.species.push_back(species(1, d, 0.4 * (1 - pf)));
  if (pf > 0) l.species.push_back(species(2, d_pf, pf));
  l.particles = n;
  return l;
}

/// Writes a case file into a fresh folder; returns the folder.
std::string write_case(const std::string& name, const std::string& text) {
  const fs::path dir = fs::path(SINTER_TEST_TMP) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "case.toml") << text;
  return dir.string();
}

/// Column `name` of a CSV file, as numbers.
std::vector<double> column(const std::string& file, const std::string& name) {
  std::ifstream in(file);
  std::string line, cell;
  std::getline(in, line);
  std::istringstream h(line);
  int idx = -1, k = 0;
  while (std::getline(h, cell, ',')) {
    if (cell == name) idx = k;
    ++k;
  }
  EXPECT_GE(idx, 0) << name << " not in " << file;
  std::vector<double> v;
  while (std::getline(in, line)) {
    std::istringstream r(line);
    for (int c = 0; std::getline(r, cell, ','); ++c)
      if (c == idx) v.push_back(std::stod(cell));
  }
  return v;
}

}  // namespace

// Pore formers are packed with the others and removed before sintering; the green porosity target
// holds after removal (by sphere volumes and by the voxel union).
TEST(Layers, PoreFormersRemovedAndGreenTargetMetAfterRemoval) {
  const MaterialTable m = test::materials_with_pore_former();
  PackingSettings ps;
  ps.lx = ps.ly = 4e-6;
  ps.seed = 5;
  PackingReport rep;
  Sample s = pack_stack({layer_of(0.5e-6, 0.3, 1.2e-6, 1200)}, m, ps, &rep);
  long pf = 0;
  double v_pf = 0, v_all = 0;
  for (std::size_t k = 0; k < s.p.size(); ++k) {
    const double v = 4.0 / 3.0 * M_PI * std::pow(s.p.radius[k], 3);
    v_all += v;
    if (s.p.material[k] == 2) {
      ++pf;
      v_pf += v;
    }
  }
  ASSERT_GT(pf, 5);
  EXPECT_NEAR(v_pf / v_all, 0.3, 0.05);  // the pore-former share of the total solid (docs/physics.md §3)
  EXPECT_NEAR(rep.porosity, 0.5, 1e-9);
  const std::size_t removed = remove_fugitive(s, m);
  EXPECT_EQ(long(removed), pf);
  for (int mat : s.p.material) EXPECT_NE(mat, 2);
  PorosityMeter meter;
  Region whole;
  whole.hi = Vec3(ps.lx, ps.ly, s.box.top_z);
  EXPECT_NEAR(meter.porosity(s, whole, 0.5e-6 / 12), 0.5, 0.01);  // union: overlaps make it a bit above
}

// Stacked layers: each layer reaches the green porosity; no pore former crosses the interface.
TEST(Layers, StackKeepsPoreFormersInsideTheirLayer) {
  const MaterialTable m = test::materials_with_pore_former();
  PackingSettings ps;
  ps.lx = ps.ly = 4.5e-6;
  ps.seed = 9;
  Sample s = pack_stack({layer_of(0.5e-6, 0.3, 1.0e-6, 900), layer_of(0.7e-6, 0.3, 1.3e-6, 400)}, m, ps, nullptr);
  const std::vector<bool> none(s.p.size(), false);
  const std::vector<double> z = layer_interfaces(s, none);
  ASSERT_EQ(z.size(), 1u);
  double worst = 0.0;
  long pf = 0;
  for (std::size_t k = 0; k < s.p.size(); ++k) {
    if (s.p.material[k] != 2) continue;
    ++pf;
    const double r = s.p.radius[k];
    // Penetration of the pore former's surface into the other layer, in its own radius.
    const double cross = s.p.layer[k] == 0 ? (s.p.x[k].z() + r - z[0]) / r : (z[0] - (s.p.x[k].z() - r)) / r;
    worst = std::max(worst, cross);
  }
  ASSERT_GT(pf, 10);
  std::printf("deepest pore-former crossing of the interface: %.3f radii\n", worst);
  // A tenth of a radius: the interface (best split of the centres) is itself uncertain by about that.
  EXPECT_LT(worst, 0.1);
  // Each layer's porosity after removal is the target.
  remove_fugitive(s, m);
  PorosityMeter meter;
  Region whole;
  whole.hi = Vec3(ps.lx, ps.ly, s.box.top_z);
  const LayeredPorosity lp = layered_porosity(s, whole, 0.5e-6 / 10, 2, 0.0, meter);
  EXPECT_NEAR(lp.layer[0], 0.5, 0.02);
  EXPECT_NEAR(lp.layer[1], 0.5, 0.02);
}

namespace {

const char* kBilayer = R"(
[case]
seed = 7
[[materials]]
name = "NiO"
phase = "electronic"
[[materials]]
name = "YSZ"
phase = "ionic"
[[layers]]
name = "fine"
particles = 1000
[[layers.species]]
material = "NiO"
diameter = 0.5e-6
spread = 0.05
volume_fraction = 0.5
[[layers.species]]
material = "YSZ"
diameter = 0.5e-6
spread = 0.05
volume_fraction = 0.5
[[layers]]
name = "coarse"
particles = 200
[[layers.species]]
material = "NiO"
diameter = 1.0e-6
spread = 0.05
volume_fraction = 0.5
[[layers.species]]
material = "YSZ"
diameter = 1.0e-6
spread = 0.05
volume_fraction = 0.5
[box]
lateral_size = 3.5e-6
[packing]
porosity = 0.5
[sintering]
stops = [0.44]
stop_layer = "fine"
[analysis]
lateral_margin = 0.5
)";

}  // namespace

// A bilayer co-sinters: each layer's porosity is in the history, the fine layer densifies faster
// (E5: τ ∝ R⁴), the interface follows the shrinking sample, and the stop refers to the named layer.
TEST(Layers, BilayerCoSintersFineLayerFaster) {
  const std::string dir = write_case("bilayer", kBilayer);
  RunOptions opt;
  opt.quiet = true;
  ASSERT_EQ(run_case(load_case(dir), opt), 0);
  const std::string hist = dir + "/output/history.csv";
  const auto fine = column(hist, "porosity_fine"), coarse = column(hist, "porosity_coarse");
  const auto iface = column(hist, "interface_0_m"), top = column(hist, "top_z_m");
  ASSERT_GT(fine.size(), 5u);
  const double d_fine = fine.front() - fine.back(), d_coarse = coarse.front() - coarse.back();
  std::printf("fine layer: %.4f -> %.4f, coarse layer: %.4f -> %.4f\n", fine.front(), fine.back(), coarse.front(),
              coarse.back());
  EXPECT_NEAR(fine.back(), 0.44, 2e-3);
  // Not 16× (E5, free layers): the shrinking fine layer drags the base of the coarse one with it.
  EXPECT_GT(d_fine, 2 * d_coarse);
  EXPECT_LT(iface.back(), iface.front());   // the interface moves down with the sample
  EXPECT_LT(top.back(), top.front());
  EXPECT_GT(iface.back(), 0.3 * top.back());  // and stays inside it
  Sample s;
  ContactNetwork net;
  MaterialTable m;
  SnapshotMeta meta;
  read_snapshot(dir + "/output/snapshots/001_stop.h5", s, net, m, meta);
  EXPECT_NE(meta.label.find("porosity of layer fine"), std::string::npos);
}

namespace {

std::string monomodal(double d, double lateral) {
  std::ostringstream os;
  os.precision(17);
  os << "[case]\nseed = 3\n[[materials]]\nname = \"NiO\"\nphase = \"electronic\"\n[[materials]]\nname = \"YSZ\"\n"
     << "phase = \"ionic\"\n[[species]]\nmaterial = \"NiO\"\ndiameter = " << d << "\nspread = 0.05\n"
     << "volume_fraction = 0.65\n[[species]]\nmaterial = \"YSZ\"\ndiameter = " << d << "\nspread = 0.05\n"
     << "volume_fraction = 0.35\n[box]\nlateral_size = " << lateral << "\nparticles = 400\n[packing]\n"
     << "porosity = 0.5\n[sintering]\nstops = [0.46, 0.43]\n[analysis]\nlateral_margin = 1.0\n";
  return os.str();
}

}  // namespace

// E5 size scaling: packings identical but for a factor 2 in size reach the same porosities at
// normalized times within 5 %, and at physical times in the ratio 2⁴.
TEST(Layers, SizeScalingOfNormalizedTime) {
  RunOptions opt;
  opt.quiet = true;
  std::vector<std::vector<double>> t(2), tau(2);
  for (int k = 0; k < 2; ++k) {
    const double f = k == 0 ? 1.0 : 2.0;
    const std::string dir = write_case("scaling" + std::to_string(k), monomodal(0.5e-6 * f, 2.5e-6 * f));
    ASSERT_EQ(run_case(load_case(dir), opt), 0);
    for (const char* stop : {"001_stop.h5", "002_stop.h5"}) {
      Sample s;
      ContactNetwork net;
      MaterialTable m;
      SnapshotMeta meta;
      read_snapshot(dir + "/output/snapshots/" + stop, s, net, m, meta);
      t[std::size_t(k)].push_back(s.time);
      tau[std::size_t(k)].push_back(meta.tau);
    }
  }
  for (std::size_t q = 0; q < 2; ++q) {
    const double n0 = t[0][q] / tau[0][q], n1 = t[1][q] / tau[1][q];
    std::printf("stop %zu: t/tau %.5g (d = 0.5 um) vs %.5g (d = 1 um), physical time ratio %.3f\n", q + 1, n0, n1,
                t[1][q] / t[0][q]);
    EXPECT_NEAR(n1 / n0, 1.0, 0.05);
    EXPECT_NEAR(t[1][q] / t[0][q], 16.0, 0.05 * 16.0);
  }
}

// Layer input errors name the file, line and key.
TEST(Layers, CaseFileErrors) {
  auto error_of = [](const std::string& text) {
    try {
      load_case(write_case("layer_errors", text));
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  std::string t = kBilayer;
  EXPECT_NE(error_of(std::string(t).replace(t.find("stop_layer = \"fine\""), 19, "stop_layer = \"mid\""))
                .find("key 'sintering.stop_layer': no layer is named \"mid\""),
            std::string::npos);
  std::printf("%s\n", error_of(std::string(t).replace(t.find("particles = 200"), 15, "particles = 200\ngreen_thickness = 1e-5")).c_str());
  EXPECT_NE(error_of(std::string(t).replace(t.find("particles = 200"), 15, "particles = 200\ngreen_thickness = 1e-5"))
                .find("key 'layers[1].green_thickness': give exactly one of 'particles' and 'green_thickness'"),
            std::string::npos);
  EXPECT_NE(error_of(t + "[[species]]\nmaterial = \"NiO\"\ndiameter = 1e-6\nvolume_fraction = 1\n")
                .find("with [[layers]], give each layer's species as [[layers.species]]"),
            std::string::npos);
  EXPECT_NE(error_of(std::string(t).replace(t.find("name = \"coarse\""), 15, "name = \"fine\""))
                .find("duplicate layer name \"fine\""),
            std::string::npos);
}

// A sintered thickness target becomes the green thickness of z-only shrinkage: t_s (1 − ε_s)/(1 − ε₀).
TEST(Layers, SinteredThicknessTarget) {
  std::string t = kBilayer;
  t.replace(t.find("particles = 200"), 15, "sintered_thickness = 20e-6\nsintered_porosity = 0.3");
  const CaseSettings cs = load_case(write_case("sintered_target", t));
  EXPECT_NEAR(cs.layers.at(1).green_thickness, 20e-6 * 0.7 / 0.5, 1e-18);
  EXPECT_EQ(cs.layers.at(1).particles, 0);
  t.replace(t.find("sintered_porosity = 0.3"), 23, "sintered_porosity = 0.6");
  EXPECT_THROW(load_case(write_case("sintered_target", t)), InputError);
}
