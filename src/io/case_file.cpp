#include "io/case_file.hpp"
#include "core/number_text.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "io/case_checks.hpp"
#include "io/toml_reader.hpp"
#include "io/solver_table.hpp"
#include "models/law_registry.hpp"

namespace fs = std::filesystem;

namespace sinter {

namespace {

Phase parse_phase(TomlSection& t) {
  const std::string p = t.choice("phase", "inert", {"electronic", "ionic", "fugitive", "inert"});
  if (p == "electronic") return Phase::Electronic;
  if (p == "ionic") return Phase::Ionic;
  if (p == "fugitive") return Phase::Fugitive;
  return Phase::Inert;
}

double positive(TomlSection& t, const std::string& key, double def) {
  const double v = t.number(key, def);
  if (!(v > 0)) t.fail(key, "must be > 0, got " + number_text(v));
  return v;
}
double positive(TomlSection& t, const std::string& key) {
  const double v = t.number(key);
  if (!(v > 0)) t.fail(key, "must be > 0, got " + number_text(v));
  return v;
}
double nonnegative(TomlSection& t, const std::string& key, double def) {
  const double v = t.number(key, def);
  if (v < 0) t.fail(key, "must be >= 0, got " + number_text(v));
  return v;
}

/// A lognormal's optional truncation d_min, d_max (m).
void parse_truncation(TomlSection& t, Species& sp) {
  if (!t.has("d_min") && !t.has("d_max")) return;
  const std::string key = t.has("d_min") ? "d_min" : "d_max";
  if (sp.distribution != SizeDistribution::Lognormal) t.fail(key, "only with distribution = \"lognormal\"");
  sp.d_min = nonnegative(t, "d_min", 0.0);
  sp.d_max = nonnegative(t, "d_max", 0.0);
  if (sp.d_max > 0 && !(sp.d_max > sp.d_min)) t.fail("d_max", "must be > d_min, got " + number_text(sp.d_max));
  const double mass = sp.window_mass();
  if (mass < 0.01)
    t.fail(key, "[d_min, d_max] holds " + number_text(mass) + " of the lognormal (median diameter, spread); at least 0.01 is needed");
  if (sp.d_min > 0) warn_diameter(t, "d_min", sp.d_min);
  if (sp.d_max > 0) warn_diameter(t, "d_max", sp.d_max);
}

/// Reads the array of species tables `key` of section t into layer (volume fractions must sum to 1);
/// returns the species' tables, for the checks of the whole case.
std::vector<TomlSection> parse_species(TomlSection& t0, const std::string& key, const MaterialTable& materials,
                                       Layer& layer) {
  auto species = t0.tables(key);
  if (species.empty()) t0.fail(key, "at least one [[" + t0.qualified(key) + "]] entry is required");
  double fsum = 0.0;
  for (auto& t : species) {
    Species sp;
    const std::string mname = t.string("material");
    sp.material = materials.find(mname);
    if (sp.material < 0) t.fail("material", "unknown material \"" + mname + "\" (declare it in [[materials]])");
    sp.name = t.string("name", mname);
    const std::string dist = t.choice("distribution", "uniform", {"uniform", "lognormal", "table"});
    sp.distribution = dist == "uniform" ? SizeDistribution::Uniform
                      : dist == "lognormal" ? SizeDistribution::Lognormal : SizeDistribution::Table;
    if (sp.distribution == SizeDistribution::Table) {
      sp.table_diameters = t.numbers("diameters");
      sp.table_fractions = t.numbers("fractions");
      if (sp.table_diameters.empty() || sp.table_diameters.size() != sp.table_fractions.size())
        t.fail("diameters", "table distribution needs 'diameters' and 'fractions' of equal, non-zero length");
      double s = 0.0;
      for (std::size_t k = 0; k < sp.table_diameters.size(); ++k) {
        if (!(sp.table_diameters[k] > 0)) t.fail("diameters", "diameters must be > 0");
        warn_diameter(t, "diameters", sp.table_diameters[k]);
        if (sp.table_fractions[k] < 0) t.fail("fractions", "fractions must be >= 0");
        s += sp.table_fractions[k];
      }
      if (std::abs(s - 1.0) > 1e-6) t.fail("fractions", "number fractions must sum to 1, got " + number_text(s));
      sp.diameter = sp.table_diameters[0];
    } else {
      sp.diameter = positive(t, "diameter");
      sp.spread = nonnegative(t, "spread", 0.0);
      if (sp.distribution == SizeDistribution::Uniform && sp.spread >= 1.0)
        t.fail("spread", "uniform spread must be < 1 (relative half-width)");
      warn_diameter(t, "diameter", sp.diameter);
    }
    parse_truncation(t, sp);
    warn_spread(t, sp);
    sp.volume_fraction = positive(t, "volume_fraction");
    if (sp.volume_fraction > 1.0) t.fail("volume_fraction", "must be <= 1");
    fsum += sp.volume_fraction;
    layer.species.push_back(sp);
    t.check_unknown();
  }
  if (std::abs(fsum - 1.0) > 1e-6)
    species[0].fail("volume_fraction", "species volume fractions must sum to 1, got " + number_text(fsum));
  return species;
}

/// The case file's TOML tree; a syntax error names the file, line and column.
toml::table parse_toml(const std::string& file) {
  try {
    return toml::parse_file(file);
  } catch (const toml::parse_error& e) {
    std::ostringstream os;
    os << file << ":" << e.source().begin.line << ":" << e.source().begin.column << ": syntax error: "
       << e.description();
    throw InputError(os.str());
  }
}

/// [case]: name (default: the case folder's name), description, seed.
void parse_case(TomlSection& top, const fs::path& p, CaseSettings& cs) {
  TomlSection c = top.table("case");
  cs.name = c.string("name", p.parent_path().filename().string());
  cs.description = c.string("description", "");
  const long seed = c.integer("seed", 1);
  if (seed < 0) c.fail("seed", "must be >= 0");
  cs.seed = std::uint64_t(seed);
  c.check_unknown();
}

/// [[materials]]: name, phase, density and elastic constants of each.
void parse_materials(TomlSection& top, CaseSettings& cs) {
  auto mats = top.tables("materials");
  if (mats.empty()) top.fail("materials", "at least one [[materials]] entry is required");
  for (auto& m : mats) {
    Material mat;
    mat.name = m.string("name");
    if (mat.name.empty()) m.fail("name", "must not be empty");
    if (cs.materials.find(mat.name) >= 0) m.fail("name", "duplicate material \"" + mat.name + "\"");
    mat.phase = parse_phase(m);
    mat.density = positive(m, "density", 6000.0);
    mat.elastic.youngs_modulus = positive(m, "youngs_modulus", mat.elastic.youngs_modulus);
    warn_material(m, mat);
    mat.elastic.poisson = m.number("poisson", mat.elastic.poisson);
    if (!(mat.elastic.poisson > -1.0 && mat.elastic.poisson < 0.5)) m.fail("poisson", "must be in (-1, 0.5)");
    mat.elastic.strength = positive(m, "bond_strength", mat.elastic.strength);
    cs.materials.items.push_back(mat);
    m.check_unknown();
  }
}

/// A layer given by its sintered thickness (m) and porosity: its green thickness needs the green
/// porosity ([packing]).
struct SinteredTarget {
  std::size_t layer;
  double thickness, porosity;
  TomlSection where;
};

/// The size of a layer: a particle count or a green thickness (key `height_key`).
void layer_size(TomlSection& t, Layer& layer, const std::string& height_key) {
  const bool has_n = t.has("particles"), has_h = t.has(height_key);
  if (has_n == has_h)
    t.fail(has_n ? height_key : "particles", "give exactly one of 'particles' and '" + height_key + "'");
  if (has_n) {
    layer.particles = t.integer("particles");
    if (layer.particles < 1) t.fail("particles", "must be >= 1");
    if (layer.particles > 50000000) t.fail("particles", "more than 5e7 particles is not supported serially");
  } else {
    layer.green_thickness = positive(t, height_key);
  }
}

/// The layers' tables: the sintered targets (resolved once the green porosity is known), where
/// each layer's keys are, and [box].
struct LayerTables {
  std::vector<SinteredTarget> targets;
  std::vector<LayerKeys> keys;
  TomlSection box;
};

/// Layers: [[layers]] each with its [[layers.species]] and size, or one layer from [[species]] +
/// [box]; and [box]'s lateral size.
LayerTables parse_layers(TomlSection& top, CaseSettings& cs) {
  auto layer_tables = top.tables("layers");
  LayerTables out{{}, {}, top.table("box")};
  TomlSection& b = out.box;
  cs.packing.lx = positive(b, "lateral_size");
  cs.packing.ly = positive(b, "lateral_size_y", cs.packing.lx);
  if (layer_tables.empty()) {
    Layer layer;
    layer.name = "layer";
    auto species = parse_species(top, "species", cs.materials, layer);
    layer_size(b, layer, "green_height");
    out.keys.push_back({species, b, layer.particles > 0 ? "particles" : "green_height"});
    cs.layers.push_back(layer);
  } else {
    if (top.has("species")) top.fail("species", "with [[layers]], give each layer's species as [[layers.species]]");
    if (b.has("particles") || b.has("green_height"))
      b.fail(b.has("particles") ? "particles" : "green_height",
             "with [[layers]], give each layer's 'particles' or 'green_thickness' in its [[layers]] entry");
    for (auto& t : layer_tables) {
      Layer layer;
      layer.name = t.string("name", "layer " + std::to_string(cs.layers.size()));
      for (const auto& other : cs.layers)
        if (other.name == layer.name) t.fail("name", "duplicate layer name \"" + layer.name + "\"");
      auto species = parse_species(t, "species", cs.materials, layer);
      if (t.has("sintered_thickness")) {
        // A sintered target: the green thickness that reaches it if the layer shrinks along z only
        // (mass conservation at fixed lateral size; the lateral shrinkage of a free pillar makes the
        // real sintered layer a few per cent thicker, which the analysis reports).
        if (t.has("particles") || t.has("green_thickness"))
          t.fail("sintered_thickness", "give one of 'particles', 'green_thickness' and 'sintered_thickness'");
        const double ts = positive(t, "sintered_thickness");
        const double es = t.number("sintered_porosity");
        out.targets.push_back({cs.layers.size(), ts, es, t});
        out.keys.push_back({species, t, "sintered_thickness"});
      } else {
        if (t.has("sintered_porosity")) t.fail("sintered_porosity", "only with 'sintered_thickness'");
        layer_size(t, layer, "green_thickness");
        out.keys.push_back({species, t, layer.particles > 0 ? "particles" : "green_thickness"});
      }
      t.check_unknown();
      cs.layers.push_back(layer);
    }
  }
  b.check_unknown();
  return out;
}

/// [packing]; resolves the sintered targets' green thicknesses.
void parse_packing(TomlSection& top, const std::vector<SinteredTarget>& sintered_targets, CaseSettings& cs) {
  TomlSection pk = top.table("packing");
  cs.packing.seed = cs.seed;
  cs.packing.porosity = pk.number("porosity", 0.5);
  if (!(cs.packing.porosity > 0.26 && cs.packing.porosity < 0.95))
    pk.fail("porosity", "green porosity must be in (0.26, 0.95) (a sphere packing cannot be denser), got " +
                            number_text(cs.packing.porosity));
  for (const auto& st : sintered_targets) {
    if (!(st.porosity > 0 && st.porosity < cs.packing.porosity))
      st.where.fail("sintered_porosity", "must be in (0, packing.porosity)");
    cs.layers[st.layer].green_thickness = st.thickness * (1 - st.porosity) / (1 - cs.packing.porosity);
  }
  cs.packing.initial_porosity = pk.number("initial_porosity", std::max(0.8, cs.packing.porosity + 0.05));
  if (!(cs.packing.initial_porosity > cs.packing.porosity && cs.packing.initial_porosity < 1))
    pk.fail("initial_porosity", "must be between packing.porosity and 1");
  cs.packing.compaction_steps = int(pk.integer("compaction_steps", 120));
  if (cs.packing.compaction_steps < 1) pk.fail("compaction_steps", "must be >= 1");
  cs.packing.relax_iterations = int(pk.integer("relax_iterations", 25));
  if (cs.packing.relax_iterations < 1) pk.fail("relax_iterations", "must be >= 1");
  cs.packing.final_iterations = int(pk.integer("final_iterations", 2000));
  cs.packing.tolerance = positive(pk, "tolerance", cs.packing.tolerance);
  cs.packing.momentum = nonnegative(pk, "momentum", cs.packing.momentum);
  if (cs.packing.momentum >= 1) pk.fail("momentum", "must be < 1");
  cs.packing.pore_former_stiffness = positive(pk, "pore_former_stiffness", cs.packing.pore_former_stiffness);
  if (cs.packing.pore_former_stiffness > 1) pk.fail("pore_former_stiffness", "must be <= 1 (relative to the powder)");
  cs.packing.placement =
      pk.choice("placement", "sequential", {"sequential", "tiled"}) == "tiled" ? Placement::Tiled : Placement::Sequential;
  cs.packing.law.adhesion_overlap = positive(pk, "adhesion_overlap", 0.005);
  cs.packing.law.break_gap = positive(pk, "bond_break_gap", 0.05);
  pk.check_unknown();
}

/// Per material-pair parameters: [[sintering.pairs]] materials = ["A", "B"], then any of the
/// keys of the reference set (cs.sintering, read before).
void parse_sintering_pairs(TomlSection& s, CaseSettings& cs) {
  const SinteringParams& sp = cs.sintering;
  for (auto& t : s.tables("pairs")) {
    const std::vector<std::string> names = t.strings("materials");
    if (names.size() != 2) t.fail("materials", "give the two materials of the pair, e.g. [\"LSM\", \"YSZ\"]");
    MaterialPairParams mp;
    mp.a = cs.materials.find(names[0]);
    mp.b = cs.materials.find(names[1]);
    if (mp.a < 0 || mp.b < 0)
      t.fail("materials", "unknown material \"" + (mp.a < 0 ? names[0] : names[1]) + "\" (declare it in [[materials]])");
    for (const auto& other : cs.pair_params)
      if ((other.a == mp.a && other.b == mp.b) || (other.a == mp.b && other.b == mp.a))
        t.fail("materials", "the pair " + names[0] + "-" + names[1] + " is given twice");
    mp.p = sp;
    mp.p.dbD0b = positive(t, "dbD0b", sp.dbD0b);
    mp.p.omega = positive(t, "omega", sp.omega);
    mp.p.Qb = nonnegative(t, "Qb", sp.Qb);
    mp.p.gamma_s = positive(t, "gamma_s", sp.gamma_s);
    mp.p.eta_particle = positive(t, "eta", sp.eta_particle);
    mp.p.eta_plane = nonnegative(t, "eta_plane", sp.eta_plane);
    mp.p.viscosity = nonnegative(t, "viscosity", sp.viscosity);
    try { SinteringLaws{mp.p}; } catch (const InputError& e) { t.fail("materials", e.what()); }
    t.check_unknown();
    cs.pair_params.push_back(mp);
  }
}

/// [sintering]: the law's reference parameters, the integrator and step control, the stops and
/// [sintering.explicit].
void parse_sintering(TomlSection& top, CaseSettings& cs) {
  TomlSection s = top.table("sintering");
  SinteringParams& sp = cs.sintering;
  sp.temperature = positive(s, "temperature", sp.temperature);
  sp.dbD0b = positive(s, "dbD0b", sp.dbD0b);
  sp.omega = positive(s, "omega", sp.omega);
  sp.Qb = nonnegative(s, "Qb", sp.Qb);
  sp.gamma_s = positive(s, "gamma_s", sp.gamma_s);
  sp.eta_particle = positive(s, "eta", sp.eta_particle);
  sp.eta_plane = nonnegative(s, "eta_plane", sp.eta_plane);
  sp.law = s.choice("law", sp.law, sintering_law_keywords());
  sp.viscosity = nonnegative(s, "viscosity", sp.viscosity);
  try { SinteringLaws{sp}; } catch (const InputError& e) { s.fail("law", e.what()); }
  warn_sintering(s, cs);
  parse_sintering_pairs(s, cs);
  cs.top = s.choice("top", "plate", {"plate", "free"}) == "plate" ? TopMode::Plate : TopMode::Free;
  cs.method = s.choice("method", "implicit", {"implicit", "explicit"}) == "implicit" ? SinteringMethod::Implicit
                                                                                  : SinteringMethod::Explicit;
  cs.control.initial_bond = s.choice("initial_bond", "coble", {"coble", "geometric"}) == "coble"
                                ? InitialBond::Coble : InitialBond::Geometric;
  const std::string integ = s.choice("integrator", "midpoint-lagged", {"midpoint-lagged", "midpoint", "euler"});
  cs.control.integrator = integ == "midpoint" ? Integrator::Midpoint
                          : integ == "euler" ? Integrator::Euler : Integrator::LaggedMidpoint;
  cs.control.bond_integration = s.choice("bond_integration", "local-exact", {"local-exact", "frozen"}) == "frozen"
                                    ? BondIntegration::Frozen : BondIntegration::LocalExact;
  cs.control.max_retries = int(s.integer("max_retries", cs.control.max_retries));
  if (cs.control.max_retries < 0) s.fail("max_retries", "must be >= 0");
  cs.control.max_dh = positive(s, "max_dh", cs.control.max_dh);
  cs.control.h_floor = positive(s, "h_floor", cs.control.h_floor);
  cs.control.max_displacement = positive(s, "max_displacement", cs.control.max_displacement);
  cs.control.displacement = s.choice("displacement", "relative", {"relative", "absolute"}) == "relative"
                                ? DisplacementMeasure::Relative : DisplacementMeasure::Absolute;
  cs.control.displacement_slack = s.number("displacement_slack", cs.control.displacement_slack);
  if (cs.control.displacement_slack < 1.0) s.fail("displacement_slack", "must be >= 1");
  cs.control.midstep_contacts = s.choice("new_contacts", "midstep", {"midstep", "step-start"}) == "midstep";
  cs.control.growth = s.number("dt_growth", cs.control.growth);
  if (cs.control.growth < 1.0) s.fail("dt_growth", "must be >= 1");
  cs.control.dt_max = nonnegative(s, "dt_max", 0.0);
  cs.control.fixed_dt = nonnegative(s, "fixed_dt", 0.0);
  cs.control.equilibrium_tol = positive(s, "equilibrium_tol", cs.control.equilibrium_tol);
  cs.max_steps = s.integer("max_steps", cs.max_steps);
  if (cs.max_steps < 1) s.fail("max_steps", "must be >= 1");
  cs.stop_porosities = s.numbers("stops");
  if (s.has("stop_layer")) {
    const std::string name = s.string("stop_layer");
    for (std::size_t l = 0; l < cs.layers.size(); ++l)
      if (cs.layers[l].name == name) cs.stop_layer = int(l);
    if (cs.stop_layer < 0) s.fail("stop_layer", "no layer is named \"" + name + "\"");
    if (cs.stop_porosities.empty()) s.fail("stop_layer", "a stop layer needs porosity 'stops'");
  }
  cs.stop_on_particle_volumes = s.choice("stop_porosity", "union", {"union", "particle-volumes"}) == "particle-volumes";
  if (cs.stop_on_particle_volumes && cs.stop_porosities.empty())
    s.fail("stop_porosity", "'particle-volumes' needs porosity 'stops'");
  cs.stop_times = s.numbers("stop_times");
  if (cs.stop_porosities.empty() && cs.stop_times.empty())
    s.fail("stops", "give a list of porosity 'stops' or normalized 'stop_times'");
  if (!cs.stop_porosities.empty() && !cs.stop_times.empty())
    s.fail("stop_times", "give either 'stops' (porosities) or 'stop_times', not both");
  for (std::size_t k = 0; k < cs.stop_porosities.size(); ++k) {
    const double e = cs.stop_porosities[k];
    if (!(e > 0 && e < cs.packing.porosity))
      s.fail("stops", "stop porosity " + number_text(e) + " must be in (0, green porosity " +
                          number_text(cs.packing.porosity) + ")");
    if (k && !(e < cs.stop_porosities[k - 1])) s.fail("stops", "stop porosities must be strictly decreasing");
  }
  for (std::size_t k = 0; k < cs.stop_times.size(); ++k) {
    if (!(cs.stop_times[k] > 0)) s.fail("stop_times", "normalized stop times must be > 0");
    if (k && !(cs.stop_times[k] > cs.stop_times[k - 1])) s.fail("stop_times", "stop times must be strictly increasing");
  }
  TomlSection ex = s.table("explicit");
  cs.explicit_integrator.mass_scaling = positive(ex, "mass_scaling", cs.explicit_integrator.mass_scaling);
  cs.explicit_integrator.safety = positive(ex, "safety", cs.explicit_integrator.safety);
  if (cs.explicit_integrator.safety > 1.0) ex.fail("safety", "must be <= 1 (fraction of the stability limit)");
  cs.explicit_integrator.damping = nonnegative(ex, "damping", 0.0);
  ex.check_unknown();
  s.check_unknown();
}

/// [analysis]: how states are measured and what each stop's analysis exports.
void parse_analysis(TomlSection& top, CaseSettings& cs) {
  TomlSection an = top.table("analysis");
  AnalysisSettings& as = cs.analysis;
  as.lateral_margin = nonnegative(an, "lateral_margin", as.lateral_margin);
  as.voxels_per_diameter = positive(an, "voxels_per_diameter", as.voxels_per_diameter);
  if (as.voxels_per_diameter < 2) an.fail("voxels_per_diameter", "must be >= 2");
  as.slab_thickness = nonnegative(an, "slab_thickness", 0.0);
  as.plane_distance = nonnegative(an, "plane_distance", as.plane_distance);
  as.free_top_depth = positive(an, "free_top_depth", as.free_top_depth);
  AnalysisExports& xp = cs.exports;
  xp.image = an.boolean("image", false);
  xp.image_voxels_per_diameter = positive(an, "image_voxels_per_diameter", xp.image_voxels_per_diameter);
  if (xp.image_voxels_per_diameter < 2) an.fail("image_voxels_per_diameter", "must be >= 2");
  const std::string fmt = an.choice("image_format", "both", {"hdf5", "raw", "both"});
  xp.formats.hdf5 = fmt != "raw";
  xp.formats.raw = fmt != "hdf5";
  xp.level_set = an.boolean("image_level_set", false);
  xp.image_whole_sample = an.choice("image_region", "measuring", {"measuring", "sample"}) == "sample";
  xp.section_axis = an.choice("section_axis", "z", {"x", "y", "z"})[0];
  xp.section_position = nonnegative(an, "section_position", xp.section_position);
  if (xp.section_position > 1) an.fail("section_position", "is a fraction of the sample extent, must be in [0, 1]");
  xp.figures = an.boolean("figures", true);
  an.check_unknown();
}

/// [solver]: the linear-solver backend and its options.
void parse_solver(TomlSection& top, CaseSettings& cs) {
  TomlSection so = top.table("solver");
  parse_solver_table(so, cs.solver);  // the backends' keys, through the registry
  if (so.has("pattern_skin")) cs.control.pattern_skin = nonnegative(so, "pattern_skin", 0.0);
  cs.control.ordering_skin = nonnegative(so, "ordering_skin", cs.control.ordering_skin);
  so.check_unknown();
}

/// [reduction] (optional): NiO → Ni after sintering.
void parse_reduction(TomlSection& top, CaseSettings& cs) {
  if (top.has("reduction")) {
    TomlSection rd = top.table("reduction");
    ReductionSettings& r = cs.reduction;
    cs.has_reduction = true;
    const std::string mname = rd.string("material");
    r.material = cs.materials.find(mname);
    if (r.material < 0) rd.fail("material", "unknown material \"" + mname + "\" (declare it in [[materials]])");
    if (rd.has("product")) {
      const std::string pname = rd.string("product");
      r.product = cs.materials.find(pname);
      if (r.product < 0) rd.fail("product", "unknown material \"" + pname + "\" (declare it in [[materials]])");
    }
    r.volume_loss = rd.number("volume_loss", r.volume_loss);
    if (!(r.volume_loss > 0 && r.volume_loss < 1)) rd.fail("volume_loss", "must be in (0, 1), got " + number_text(r.volume_loss));
    r.increments = int(rd.integer("increments", r.increments));
    if (r.increments < 1) rd.fail("increments", "must be >= 1");
    r.records = rd.numbers("records");
    for (std::size_t k = 0; k < r.records.size(); ++k) {
      if (!(r.records[k] > 0 && r.records[k] <= r.volume_loss))
        rd.fail("records", "record volume loss " + number_text(r.records[k]) + " must be in (0, volume_loss]");
      if (k && !(r.records[k] > r.records[k - 1])) rd.fail("records", "record volume losses must be increasing");
    }
    if (r.records.empty() || r.records.back() < r.volume_loss) r.records.push_back(r.volume_loss);
    for (double k : rd.numbers("from_stops")) {
      const long stop = long(k);
      const std::size_t nstops = cs.stop_porosities.empty() ? cs.stop_times.size() : cs.stop_porosities.size();
      if (double(stop) != k || stop < 1 || std::size_t(stop) > nstops)
        rd.fail("from_stops", "stop " + number_text(k) + " is not one of the sintering stops 1.." + std::to_string(nstops));
      r.from_stops.push_back(int(stop));
    }
    r.max_cutbacks = int(rd.integer("max_cutbacks", r.max_cutbacks));
    if (r.max_cutbacks < 0) rd.fail("max_cutbacks", "must be >= 0");
    r.max_rounds = int(rd.integer("max_rounds", r.max_rounds));
    if (r.max_rounds < 1) rd.fail("max_rounds", "must be >= 1");
    r.newton.tolerance = positive(rd, "newton_tolerance", r.newton.tolerance);
    r.linear_rtol = positive(rd, "linear_rtol", r.linear_rtol);
    if (r.linear_rtol >= 0.1) rd.fail("linear_rtol", "must be < 0.1");
    r.adaptive_rtol = rd.boolean("adaptive_rtol", r.adaptive_rtol);
    r.linear_rtol_max = positive(rd, "linear_rtol_max", r.linear_rtol_max);
    if (!(r.linear_rtol_max >= r.linear_rtol && r.linear_rtol_max < 1))
      rd.fail("linear_rtol_max", "must be in [linear_rtol, 1), got " + number_text(r.linear_rtol_max));
    r.cholmod_lagged = rd.choice("cholmod_reuse", "lagged", {"lagged", "fresh"}) == "lagged";
    r.newton.max_iterations = int(rd.integer("newton_max_iterations", r.newton.max_iterations));
    if (r.newton.max_iterations < 1) rd.fail("newton_max_iterations", "must be >= 1");
    rd.check_unknown();
  }
}

/// [output]: the output folder, progress lines and checkpoints.
void parse_output(TomlSection& top, CaseSettings& cs) {
  TomlSection out = top.table("output");
  cs.output_directory = out.string("directory", "output");
  cs.progress_every = int(out.integer("progress_every", 10));
  if (cs.progress_every < 1) out.fail("progress_every", "must be >= 1");
  cs.checkpoint_steps = int(out.integer("checkpoint_steps", cs.checkpoint_steps));
  if (cs.checkpoint_steps < 0) out.fail("checkpoint_steps", "must be >= 0 (0: no step checkpoints)");
  cs.checkpoint_minutes = out.number("checkpoint_minutes", cs.checkpoint_minutes);
  if (!(cs.checkpoint_minutes >= 0)) out.fail("checkpoint_minutes", "must be >= 0 (0: no wall-time checkpoints)");
  out.check_unknown();
}
}  // namespace

std::string case_hash(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::uint64_t h = 1469598103934665603ull;  // FNV-1a 64
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  std::ostringstream os;
  os << std::hex << std::setw(16) << std::setfill('0') << h;
  return os.str();
}

CaseSettings load_case(const std::string& path) {
  CaseSettings cs;
  fs::path p(path);
  if (fs::is_directory(p)) p /= "case.toml";
  SINTER_VERIFY(fs::exists(p), InputError, "case file not found: " << p.string());
  cs.file = p.string();
  cs.directory = p.parent_path().empty() ? "." : p.parent_path().string();
  const toml::table root = parse_toml(cs.file);
  TomlSection top(&root, "", cs.file, 1, &cs.warnings);
  parse_case(top, p, cs);
  parse_materials(top, cs);
  LayerTables layer_tables = parse_layers(top, cs);
  parse_packing(top, layer_tables.targets, cs);
  check_composition(cs, layer_tables.keys);
  check_geometry(cs, layer_tables.keys, layer_tables.box);
  parse_sintering(top, cs);
  parse_analysis(top, cs);
  parse_solver(top, cs);
  parse_reduction(top, cs);
  parse_output(top, cs);
  top.check_unknown();
  if (!fs::path(cs.output_directory).is_absolute())
    cs.output_directory = (fs::path(cs.directory) / cs.output_directory).string();
  return cs;
}

}  // namespace sinter
