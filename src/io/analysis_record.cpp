#include "io/analysis_record.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/error.hpp"
#include "io/snapshot.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using nlohmann::ordered_json;

namespace sinter {

namespace {

/// NaN (unknown) becomes null.
ordered_json num(double v) { return std::isfinite(v) ? ordered_json(v) : ordered_json(nullptr); }

std::string pair_name(const MaterialTable& mats, int a, int b) {
  return mats.items[std::size_t(a)].name + "-" + mats.items[std::size_t(b)].name;
}

std::string csv_num(double v) {
  if (!std::isfinite(v)) return "";
  char b[32];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

}  // namespace

std::string analysis_json(const MicrostructureReport& r, const MaterialTable& mats, const RecordSource& src,
                          const VoxelImageSummary* image) {
  ordered_json j;
  j["format"] = "sinter-analysis";
  j["version"] = 1;
  j["units"] = "SI: lengths m, surfaces per volume 1/m, TPB per volume 1/m^2";
  j["source"] = {{"snapshot", src.snapshot},
                 {"stage", src.stage},
                 {"label", src.label},
                 {"step", src.step},
                 {"time_s", src.time},
                 {"normalized_time", src.tau > 0 ? num(src.time / src.tau) : ordered_json(nullptr)},
                 {"green_reference", src.green.empty() ? ordered_json(nullptr) : ordered_json(src.green)}};
  ordered_json green = nullptr;
  if (r.green)
    green = {{"height_m", r.green->height},
             {"extent_x_m", r.green->extent_x},
             {"extent_y_m", r.green->extent_y},
             {"column_height_m", r.green->column_height},
             {"porosity", r.green->porosity}};
  j["sample"] = {{"particles", r.particles},
                 {"particles_in_region", r.particles_in_region},
                 {"height_m", r.height},
                 {"extent_x_m", r.extent_x},
                 {"extent_y_m", r.extent_y},
                 {"mean_diameter_m", r.mean_diameter},
                 {"sauter_diameter_m", r.sauter_diameter},
                 {"small_diameter_m", r.small_diameter},
                 {"green", green},
                 {"shrinkage", {{"z", num(r.shrink_z)}, {"x", num(r.shrink_x)}, {"y", num(r.shrink_y)}}}};
  j["region"] = {{"lo_m", {r.region.lo.x(), r.region.lo.y(), r.region.lo.z()}},
                 {"hi_m", {r.region.hi.x(), r.region.hi.y(), r.region.hi.z()}},
                 {"volume_m3", r.region.volume()}};
  ordered_json prof = ordered_json::array(), layers = ordered_json::array();
  for (const auto& p : r.profile)
    prof.push_back({{"z_lo_m", p.z_lo}, {"z_hi_m", p.z_hi}, {"porosity", p.porosity}, {"layer", p.layer}});
  for (const auto& l : r.layers)
    layers.push_back({{"layer", l.layer}, {"z_lo_m", l.z_lo}, {"z_hi_m", l.z_hi}, {"porosity", num(l.porosity)},
                      {"particles", l.particles}});
  j["porosity"] = {{"value", r.porosity},
                   {"error_estimate", r.porosity_error},
                   {"method", "union of spheres sampled at voxel centres (exact along x rows), O(h^2)"},
                   {"voxel_m", r.voxel},
                   {"profile", prof},
                   {"layers", layers}};
  j["pore_surface"] = {{"e9_per_m", r.pore_surface}, {"e10_bound_per_m", r.pore_surface_bound}};
  ordered_json tpb_pairs = ordered_json::array();
  for (const auto& p : r.pairs)
    if (p.electronic_ionic)
      tpb_pairs.push_back({{"materials", {mats.items[std::size_t(p.a)].name, mats.items[std::size_t(p.b)].name}},
                           {"per_m2", num(p.tpb_density)}});
  j["tpb"] = {{"total_per_m2", r.tpb_total},
              {"active_per_m2", r.tpb_active},
              {"electronic_fraction", r.electronic_fraction},
              {"e11_coordination_per_m2", num(r.e11_coordination)},
              {"e11_thickness_per_m2", num(r.e11_thickness)},
              {"pairs", tpb_pairs}};
  ordered_json cpairs = ordered_json::array();
  for (const auto& p : r.pairs)
    cpairs.push_back({{"materials", {mats.items[std::size_t(p.a)].name, mats.items[std::size_t(p.b)].name}},
                      {"contacts", p.contacts},
                      {"mean_bond_radius_m", p.mean_bond_radius},
                      {"std_bond_radius_m", p.std_bond_radius},
                      {"mean_a_over_r", p.mean_a_over_r}});
  j["contacts"] = {{"pair_contacts", r.pair_contacts},
                   {"plane_contacts", r.plane_contacts},
                   {"mean_coordination", r.mean_coordination},
                   {"mean_coordination_all", r.mean_coordination_all},
                   {"histogram", r.coordination_histogram},
                   {"bond_radius",
                    {{"mean_m", r.mean_bond_radius},
                     {"std_m", r.std_bond_radius},
                     {"mean_a_over_r", r.mean_a_over_r},
                     {"std_a_over_r", r.std_a_over_r}}},
                   {"pairs", cpairs}};
  ordered_json perc = ordered_json::array();
  for (const auto& p : r.percolation)
    perc.push_back({{"phase", phase_name(p.phase)},
                    {"particles", p.particles},
                    {"volume_m3", p.volume},
                    {"clusters", p.clusters},
                    {"largest_cluster_particles", p.largest_cluster},
                    {"largest_fraction", p.largest_fraction},
                    {"spanning_fraction", p.spanning_fraction},
                    {"bottom_fraction", p.bottom_fraction},
                    {"top_fraction", p.top_fraction},
                    {"spanning_clusters", p.spanning_clusters}});
  j["percolation"] = perc;
  if (image) {
    ordered_json fr = ordered_json::array();
    for (double f : image->label_fraction) fr.push_back(f);
    const auto& g = image->grid;
    j["voxel_image"] = {{"dimensions_xyz", {g.nx, g.ny, g.nz}},
                        {"voxel_m", g.voxel},
                        {"origin_m", {g.origin.x(), g.origin.y(), g.origin.z()}},
                        {"porosity", image->porosity},
                        {"label_fractions", fr},
                        {"surface_faces_per_m", image->surface_faces},
                        {"surface_levelset_per_m", image->surface_levelset > 0 ? num(image->surface_levelset)
                                                                              : ordered_json(nullptr)}};
  } else {
    j["voxel_image"] = nullptr;
  }
  return j.dump(2) + "\n";
}

std::vector<std::string> write_analysis_record(const std::string& stem, const MicrostructureReport& r,
                                               const MaterialTable& mats, const RecordSource& src,
                                               const VoxelImageSummary* image) {
  std::vector<std::string> files;
  auto put = [&](const std::string& suffix, const std::string& text) {
    write_text_atomic(stem + suffix, text);
    files.push_back(stem + suffix);
  };
  put(".analysis.json", analysis_json(r, mats, src, image));
  {
    std::ostringstream os;
    os << "z_lo_m,z_hi_m,porosity,layer\n";
    for (const auto& p : r.profile)
      os << csv_num(p.z_lo) << "," << csv_num(p.z_hi) << "," << csv_num(p.porosity) << "," << p.layer << "\n";
    put(".profile.csv", os.str());
  }
  {
    std::ostringstream os;
    os << "material_a,material_b,contacts,mean_bond_radius_m,std_bond_radius_m,mean_a_over_r,electronic_ionic,tpb_per_m2\n";
    for (const auto& p : r.pairs)
      os << mats.items[std::size_t(p.a)].name << "," << mats.items[std::size_t(p.b)].name << "," << p.contacts << ","
         << csv_num(p.mean_bond_radius) << "," << csv_num(p.std_bond_radius) << "," << csv_num(p.mean_a_over_r) << ","
         << (p.electronic_ionic ? 1 : 0) << "," << csv_num(p.tpb_density) << "\n";
    put(".pairs.csv", os.str());
  }
  {
    std::ostringstream os;
    os << "coordination,particles\n";
    for (std::size_t k = 0; k < r.coordination_histogram.size(); ++k) os << k << "," << r.coordination_histogram[k] << "\n";
    put(".coordination.csv", os.str());
  }
  {
    std::ostringstream os;
    os << "phase,particles,volume_m3,clusters,largest_cluster_particles,largest_fraction,spanning_fraction,"
          "bottom_fraction,top_fraction,spanning_clusters\n";
    for (const auto& p : r.percolation)
      os << phase_name(p.phase) << "," << p.particles << "," << csv_num(p.volume) << "," << p.clusters << ","
         << p.largest_cluster << "," << csv_num(p.largest_fraction) << "," << csv_num(p.spanning_fraction) << ","
         << csv_num(p.bottom_fraction) << "," << csv_num(p.top_fraction) << "," << p.spanning_clusters << "\n";
    put(".percolation.csv", os.str());
  }
  if (!r.layers.empty()) {
    std::ostringstream os;
    os << "layer,z_lo_m,z_hi_m,porosity,particles\n";
    for (const auto& l : r.layers)
      os << l.layer << "," << csv_num(l.z_lo) << "," << csv_num(l.z_hi) << "," << csv_num(l.porosity) << "," << l.particles
         << "\n";
    put(".layers.csv", os.str());
  }
  return files;
}

void write_section_csv(const std::string& path, const std::vector<SectionDisk>& disks, const MaterialTable& mats,
                       char axis, double position) {
  std::ostringstream os;
  const char* uv = axis == 'z' ? "x,y" : axis == 'y' ? "x,z" : "y,z";
  os << "# section " << axis << " = " << csv_num(position) << " m; in-plane axes (u, v) = (" << uv << "); materials";
  for (std::size_t m = 0; m < mats.size(); ++m) os << " " << m << "=" << mats.items[m].name;
  os << "\nu_m,v_m,r_m,material,coordination,id\n";
  for (const auto& d : disks)
    os << csv_num(d.u) << "," << csv_num(d.v) << "," << csv_num(d.r) << "," << d.material << "," << d.coordination
       << "," << d.id << "\n";
  write_text_atomic(path, os.str());
}

std::string summary_table(const MicrostructureReport& r, const MaterialTable& mats) {
  std::ostringstream os;
  char b[256];
  auto line = [&](const char* name, const std::string& value, const char* note = "") {
    std::snprintf(b, sizeof b, "  %-34s %-22s %s\n", name, value.c_str(), note);
    os << b;
  };
  auto f = [](const char* fmt, double v) {
    if (!std::isfinite(v)) return std::string("n/a");
    char c[64];
    std::snprintf(c, sizeof c, fmt, v);
    return std::string(c);
  };
  line("particles (in region)", std::to_string(r.particles) + " (" + std::to_string(r.particles_in_region) + ")");
  line("height / extent x / y (um)",
       f("%.3f", r.height * 1e6) + " / " + f("%.3f", r.extent_x * 1e6) + " / " + f("%.3f", r.extent_y * 1e6));
  line("shrinkage z / x / y", f("%.4f", r.shrink_z) + " / " + f("%.4f", r.shrink_x) + " / " + f("%.4f", r.shrink_y),
       "relative to the green state");
  line("porosity", f("%.4f", r.porosity) + " +- " + f("%.1e", r.porosity_error), "voxel-centre union");
  line("pore surface E9 (1/um)", f("%.4f", r.pore_surface * 1e-6),
       (std::string("E10 bound ") + f("%.4f", r.pore_surface_bound * 1e-6)).c_str());
  line("TPB total / active (1/um^2)", f("%.4f", r.tpb_total * 1e-12) + " / " + f("%.4f", r.tpb_active * 1e-12));
  line("TPB E11 Z-form / t-form (1/um^2)",
       f("%.4f", r.e11_coordination * 1e-12) + " / " + f("%.4f", r.e11_thickness * 1e-12),
       (std::string("Phi = ") + f("%.3f", r.electronic_fraction)).c_str());
  for (const auto& p : r.pairs)
    if (p.electronic_ionic)
      line(("  TPB " + pair_name(mats, p.a, p.b) + " (1/um^2)").c_str(), f("%.4f", p.tpb_density * 1e-12));
  line("coordination (region / all)", f("%.3f", r.mean_coordination) + " / " + f("%.3f", r.mean_coordination_all));
  line("bond radius a (nm), a/R", f("%.1f", r.mean_bond_radius * 1e9) + ", " + f("%.3f", r.mean_a_over_r),
       (std::string("spread ") + f("%.1f", r.std_bond_radius * 1e9) + " nm").c_str());
  for (const auto& p : r.pairs)
    line(("  contacts " + pair_name(mats, p.a, p.b)).c_str(),
         std::to_string(p.contacts) + ", a/R " + f("%.3f", p.mean_a_over_r));
  for (const auto& p : r.percolation)
    line((std::string("percolation ") + phase_name(p.phase)).c_str(),
         f("%.3f", p.spanning_fraction) + " spanning",
         (f("%.3f", p.bottom_fraction) + " to bottom, " + f("%.3f", p.top_fraction) + " to top; " +
          std::to_string(p.clusters) + " clusters, largest " + f("%.3f", p.largest_fraction))
             .c_str());
  for (const auto& l : r.layers)
    line(("layer " + std::to_string(l.layer) + " porosity").c_str(), f("%.4f", l.porosity),
         (f("%.2f", l.z_lo * 1e6) + "-" + f("%.2f", l.z_hi * 1e6) + " um").c_str());
  return os.str();
}

int collect_series(const std::string& folder, const std::string& csv_path) {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(folder)) {
    const std::string n = e.path().filename().string();
    if (n.size() > 14 && n.compare(n.size() - 14, 14, ".analysis.json") == 0) files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  std::vector<json> recs;
  for (const auto& p : files) {
    std::ifstream in(p);
    try {
      recs.push_back(json::parse(in));
    } catch (const json::exception& e) {
      throw InputError(p.string() + ": not a valid analysis record (" + e.what() + ")");
    }
  }
  auto get = [](const json& j, std::initializer_list<const char*> path) -> std::string {
    const json* c = &j;
    for (const char* k : path) {
      if (!c->is_object() || !c->contains(k)) return "";
      c = &(*c)[k];
    }
    if (c->is_number()) return csv_num(c->get<double>());
    if (c->is_string()) return c->get<std::string>();
    return "";
  };
  // Columns that depend on the materials: union over the records, in first-seen order.
  std::vector<std::string> phases, tpb_pairs;
  for (const auto& r : recs) {
    for (const auto& p : r.value("percolation", json::array()))
      if (std::find(phases.begin(), phases.end(), p.value("phase", "")) == phases.end())
        phases.push_back(p.value("phase", ""));
    for (const auto& p : r["tpb"].value("pairs", json::array())) {
      const std::string n = p["materials"][0].get<std::string>() + "_" + p["materials"][1].get<std::string>();
      if (std::find(tpb_pairs.begin(), tpb_pairs.end(), n) == tpb_pairs.end()) tpb_pairs.push_back(n);
    }
  }
  std::ostringstream os;
  os << "snapshot,stage,step,time_s,normalized_time,porosity,porosity_error,pore_surface_per_m,pore_surface_bound_per_m,"
        "tpb_total_per_m2,tpb_active_per_m2,tpb_e11_coordination_per_m2,tpb_e11_thickness_per_m2,mean_coordination,"
        "mean_bond_radius_m,mean_a_over_r,height_m,extent_x_m,extent_y_m,shrink_z,shrink_x,shrink_y";
  for (const auto& p : phases) os << ",spanning_" << p;
  for (const auto& p : tpb_pairs) os << ",tpb_" << p << "_per_m2";
  os << "\n";
  for (const auto& r : recs) {
    os << get(r, {"source", "snapshot"}) << "," << get(r, {"source", "stage"}) << "," << get(r, {"source", "step"}) << ","
       << get(r, {"source", "time_s"}) << "," << get(r, {"source", "normalized_time"}) << ","
       << get(r, {"porosity", "value"}) << "," << get(r, {"porosity", "error_estimate"}) << ","
       << get(r, {"pore_surface", "e9_per_m"}) << "," << get(r, {"pore_surface", "e10_bound_per_m"}) << ","
       << get(r, {"tpb", "total_per_m2"}) << "," << get(r, {"tpb", "active_per_m2"}) << ","
       << get(r, {"tpb", "e11_coordination_per_m2"}) << "," << get(r, {"tpb", "e11_thickness_per_m2"}) << ","
       << get(r, {"contacts", "mean_coordination"}) << "," << get(r, {"contacts", "bond_radius", "mean_m"}) << ","
       << get(r, {"contacts", "bond_radius", "mean_a_over_r"}) << "," << get(r, {"sample", "height_m"}) << ","
       << get(r, {"sample", "extent_x_m"}) << "," << get(r, {"sample", "extent_y_m"}) << ","
       << get(r, {"sample", "shrinkage", "z"}) << "," << get(r, {"sample", "shrinkage", "x"}) << ","
       << get(r, {"sample", "shrinkage", "y"});
    for (const auto& ph : phases) {
      std::string v;
      for (const auto& p : r.value("percolation", json::array()))
        if (p.value("phase", "") == ph) v = csv_num(p.value("spanning_fraction", 0.0));
      os << "," << v;
    }
    for (const auto& name : tpb_pairs) {
      std::string v;
      for (const auto& p : r["tpb"].value("pairs", json::array()))
        if (p["materials"][0].get<std::string>() + "_" + p["materials"][1].get<std::string>() == name &&
            p["per_m2"].is_number())
          v = csv_num(p["per_m2"].get<double>());
      os << "," << v;
    }
    os << "\n";
  }
  write_text_atomic(csv_path, os.str());
  return int(recs.size());
}

}  // namespace sinter
