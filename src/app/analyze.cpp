#include "app/analyze.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <sys/wait.h>
#include <unistd.h>

#include "analysis/section.hpp"
#include "analysis/voxel_image.hpp"
#include "core/error.hpp"
#include "io/snapshot.hpp"
#include "io/voxel_io.hpp"
#include "parallel/partition.hpp"

namespace fs = std::filesystem;

namespace sinter {

namespace {

std::string stem_of(const std::string& snapshot) {
  fs::path p(snapshot);
  return (p.parent_path() / p.stem()).string();
}

std::string quoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

/// Reads a snapshot to analyse: on several processes by ranges into shares (each rank its own
/// particles, their ghosts, with their images across the periodic boundaries of a green state, and
/// contacts: no rank holds the whole); on one process whole.
void read_analysed_state(const std::string& path, const ProcessGroup& group, Sample& s, ContactNetwork& net,
                         MaterialTable& mats, SnapshotMeta& meta) {
  if (group.serial()) return read_snapshot(path, s, net, mats, meta);
  read_snapshot_part(path, group, s, net, mats, meta);
  complete_share(s, net, group, 3.0 * s.max_radius());  // the contact reach of the overlaps, and a margin
}

/// The share the analysis measures of a share held in memory (collective): its owned particles,
/// the ghosts within the analysis' halo and the contacts with an owned end, as
/// read_analysed_state makes them of the snapshot written from it.
void analysed_share(const Sample& s, const ContactNetwork& net, const ProcessGroup& group, Sample& a,
                    ContactNetwork& an) {
  const int n_owned = s.share.n_owned, n_local = int(s.p.size());
  a = Sample{};
  a.box = s.box;
  a.time = s.time;
  a.step = s.step;
  for (std::size_t k = 0; k < std::size_t(n_owned); ++k)
    a.p.add(s.p.id[k], s.p.x[k], s.p.radius[k], s.p.material[k], s.p.species[k], s.p.layer[k]);
  a.share = Share{true, s.share.n_global, s.share.owned_begin, n_owned, {}, 0.0, 0.0};
  set_whole_radii(a, group);
  an.clear();
  for (std::size_t c = 0; c < net.size(); ++c) {
    const bool pair = net.kind[c] == ContactKind::Pair;
    const int i = net.i[c], j = pair ? net.j[c] : -1;
    if (i >= n_owned && !(j >= 0 && j < n_owned)) continue;
    int gi = s.share.global_node(i, n_local), gj = pair ? s.share.global_node(j, n_local) : -1;
    if (pair && gj < gi) std::swap(gi, gj);  // as ContactNetwork::add orders a pair
    an.i.push_back(gi);
    an.j.push_back(gj);
    an.kind.push_back(net.kind[c]);
    an.a2.push_back(net.a2[c]);
    an.h.push_back(net.h[c]);
  }
  complete_share(a, an, group, 3.0 * a.max_radius());  // as read_analysed_state
}

/// The elements of every rank's v, in rank order, on rank 0 (empty elsewhere; collective).
template <class T>
std::vector<T> gather_to_writer(const std::vector<T>& v, const ProcessGroup& group) {
  std::vector<std::vector<char>> send(static_cast<std::size_t>(group.size()));
  for (const T& e : v) put_bytes(send[0], e);
  const std::vector<char> got = group.exchange(send);
  std::vector<T> out(got.size() / sizeof(T));
  std::size_t at = 0;
  for (T& e : out) e = get_bytes<T>(got, at);
  return out;
}

/// A particle as it travels to rank 0 for the voxel image.
struct ImageParticle {
  double x, y, z, r;
  int material;
};

/// The whole sample's particles (position, radius, material; box and clock) of a share, on rank 0.
Sample gather_particles_to_writer(const Sample& s, const ProcessGroup& group) {
  std::vector<ImageParticle> mine;
  for (int a = 0; a < s.share.n_owned; ++a) {
    const Vec3& x = s.p.x[std::size_t(a)];
    mine.push_back({x.x(), x.y(), x.z(), s.p.radius[std::size_t(a)], s.p.material[std::size_t(a)]});
  }
  Sample whole;
  whole.box = s.box;
  whole.time = s.time;
  whole.step = s.step;
  long id = 0;
  for (const ImageParticle& q : gather_to_writer(mine, group)) whole.p.add(id++, Vec3(q.x, q.y, q.z), q.r, q.material, 0, 0);
  return whole;
}
}  // namespace

std::string find_green(const std::string& snapshot) {
  const fs::path dir = fs::path(snapshot).parent_path().empty() ? fs::path(".") : fs::path(snapshot).parent_path();
  std::vector<fs::path> found;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    if (n.size() > 9 && n.compare(n.size() - 9, 9, "_green.h5") == 0) found.push_back(e.path());
  }
  std::sort(found.begin(), found.end());
  return found.empty() ? std::string() : found.front().string();
}


namespace {
/// The shell command that draws figures with args, or "" (after a warning) if the script is missing.
std::string figure_command(const std::string& args, bool quiet) {
  const char* env = std::getenv("SINTER_TOOLS_DIR");
  const std::string dir = env && *env ? env : SINTER_TOOLS_DIR;
  const std::string script = dir + "/sinter_figures.py";
  if (!fs::exists(script)) {
    std::fprintf(stderr, "warning: figure script %s not found (set SINTER_TOOLS_DIR); no figures\n", script.c_str());
    return "";
  }
  // The Debian interpreter is the one apt's python3-matplotlib belongs to; SINTER_PYTHON overrides.
  const char* py_env = std::getenv("SINTER_PYTHON");
  const std::string python = py_env && *py_env ? py_env : fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  return quoted(python) + " " + quoted(script) + " " + args + (quiet ? " >/dev/null" : "");
}
void warn_figures_failed() {
  std::fprintf(stderr, "warning: figures failed (python3 with matplotlib needed: apt-get install python3-matplotlib)\n");
}
}  // namespace

bool run_figure_script(const std::string& args, bool quiet) {
  const std::string cmd = figure_command(args, quiet);
  if (cmd.empty()) return false;
  if (std::system(cmd.c_str()) != 0) {
    warn_figures_failed();
    return false;
  }
  return true;
}

bool FigureJobs::start(const std::string& args, const std::string& key) {
  bool ok = true;
  for (std::size_t k = 0; k < jobs_.size();)
    if (jobs_[k].second == key) wait_for(k, ok);
    else ++k;
  if (!ok) warn_figures_failed();
  const std::string cmd = figure_command(args, true);
  if (cmd.empty()) return false;
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  if (pid < 0) return run_figure_script(args, true);  // no process to spare: draw them now
  jobs_.emplace_back(pid, key);
  return true;
}

void FigureJobs::wait_for(std::size_t k, bool& ok) {
  int status = 0;
  if (waitpid(jobs_[k].first, &status, 0) < 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) ok = false;
  jobs_.erase(jobs_.begin() + long(k));
}

bool FigureJobs::wait_all() {
  bool ok = true;
  while (!jobs_.empty()) wait_for(0, ok);
  if (!ok) warn_figures_failed();
  return ok;
}

namespace {
/// Measures a state and writes its records beside `snapshot` (analyze_snapshot, analyze_state);
/// t0: when the analysis began.
std::string analyze_measured(const std::string& snapshot, const StateRef& st, const AnalyzeOptions& opt,
                             std::chrono::steady_clock::time_point t0);
}  // namespace

std::string analyze_snapshot(const std::string& snapshot, const AnalyzeOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  Sample s;
  ContactNetwork net;
  MaterialTable mats;
  SnapshotMeta meta;
  read_analysed_state(snapshot, opt.group, s, net, mats, meta);
  return analyze_measured(snapshot, {s, net, mats, meta}, opt, t0);
}

std::string analyze_state(const std::string& snapshot, const StateRef& st, const AnalyzeOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  if (opt.group.serial()) return analyze_measured(snapshot, st, opt, t0);
  // On several processes the analysis always measures shares, also of a state every rank holds whole.
  Sample s;
  ContactNetwork net;
  if (st.s.share.active) {
    analysed_share(st.s, st.net, opt.group, s, net);
  } else {
    owned_part(st.s, st.net, opt.group, s, net);
    complete_share(s, net, opt.group, 3.0 * s.max_radius());  // as read_analysed_state
  }
  return analyze_measured(snapshot, {s, net, st.mats, st.meta}, opt, t0);
}

namespace {
/// The section of a state through its plane (a share's disks gathered on rank 0, in the order of
/// the particles); `position`, the plane's place along the axis (m).
std::vector<SectionDisk> state_section(const Sample& s, const ContactNetwork& net, const MaterialTable& mats,
                                       const MicrostructureReport& rep, const AnalyzeOptions& opt, Region& bounds,
                                       double& position) {
  const int axis = opt.exports.section_axis == 'x' ? 0 : opt.exports.section_axis == 'y' ? 1 : 2;
  const std::size_t own = std::size_t(owned_count(s));
  bounds = whole_bounds(surface_bounds(s, [own](std::size_t k) { return k < own; }), share_group(s, opt.group));
  const double lo = axis == 2 ? 0.0 : bounds.lo[axis], hi = axis == 2 ? rep.height : bounds.hi[axis];
  position = lo + opt.exports.section_position * (hi - lo);
  std::vector<SectionDisk> disks = section_disks(s, mats, analysis_bonds(s, net), axis, position);
  if (s.share.active) disks = gather_to_writer(disks, opt.group);
  return disks;
}

std::string analyze_measured(const std::string& snapshot, const StateRef& st, const AnalyzeOptions& opt,
                             std::chrono::steady_clock::time_point t0) {
  const Sample& s = st.s;
  const ContactNetwork& net = st.net;
  const MaterialTable& mats = st.mats;
  const SnapshotMeta& meta = st.meta;
  const bool share = s.share.active;

  RecordSource src;
  src.snapshot = fs::path(snapshot).filename().string();
  src.stage = meta.stage;
  src.label = meta.label;
  src.step = s.step;
  src.time = s.time;
  src.tau = meta.tau;
  GreenReference green;
  bool have_green = false;
  if (meta.stage == snapshot_stage(StageKind::Packing) && opt.green.empty()) {
    green = green_reference(s, mats, opt.settings, opt.group);
    have_green = true;
    src.green = src.snapshot;
  } else {
    const std::string gpath = opt.green.empty() ? find_green(snapshot) : opt.green;
    if (!gpath.empty()) {
      // On several processes each rank reads its own particles of the green state (the green
      // reference needs no ghosts and no contacts), so that no rank holds the whole sample.
      Sample g;
      ContactNetwork gn;
      MaterialTable gm;
      SnapshotMeta gmeta;
      if (opt.group.serial()) read_snapshot(gpath, g, gn, gm, gmeta);
      else read_snapshot_part(gpath, opt.group, g, gn, gm, gmeta);
      green = green_reference(g, gm, opt.settings, opt.group);
      have_green = true;
      src.green = fs::path(gpath).filename().string();
    }
  }
  const MicrostructureReport rep =
      analyze_microstructure(s, net, mats, opt.settings, have_green ? &green : nullptr, opt.group);
  const std::string stem = stem_of(snapshot);
  std::vector<std::string> files;

  Region bounds;
  double position = 0.0;
  const std::vector<SectionDisk> disks = state_section(s, net, mats, rep, opt, bounds, position);
  // The voxel image is drawn by rank 0 from the whole sample's particles: a share's are gathered there.
  Sample whole_particles;
  if (share && opt.exports.image) whole_particles = gather_particles_to_writer(s, opt.group);
  if (!opt.group.writer()) return summary_table(rep, mats);  // rank 0 writes the files
  const Sample& whole = share ? whole_particles : s;
  write_section_csv(stem + ".section.csv", disks, mats, opt.exports.section_axis, position);
  files.push_back(stem + ".section.csv");
  const double t_analysis = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  std::string out = src.snapshot + " (" + meta.label + ")\n" + summary_table(rep, mats);
  char b[256];
  std::snprintf(b, sizeof b, "  analysis took %.2f s\n", t_analysis);
  out += b;

  std::optional<VoxelImageSummary> image;
  if (opt.exports.image) {
    const auto t1 = std::chrono::steady_clock::now();
    const double voxel = rep.small_diameter / opt.exports.image_voxels_per_diameter;
    Region box = rep.region;  // a periodic box is its own whole sample
    if (opt.exports.image_whole_sample && !s.box.periodic_xy) {
      box = bounds;
      box.lo.z() = 0.0;
      if (s.box.top == TopMode::Plate) box.hi.z() = s.box.top_z;
    }
    const VoxelGrid g = voxel_grid(box, voxel);
    const double voxels = double(g.nx) * g.ny * g.nz;
    const double bytes = voxels * ((opt.exports.formats.hdf5 ? 1 : 0) + (opt.exports.formats.raw ? 1 : 0) +
                                   (opt.exports.level_set && opt.exports.formats.hdf5 ? 4 : 0));
    SINTER_VERIFY(voxels < 4e10, InputError,
                  "voxel image of " << g.nx << " x " << g.ny << " x " << g.nz << " voxels (" << bytes / 1e9
                                    << " GB) is too large; lower image_voxels_per_diameter (now "
                                    << opt.exports.image_voxels_per_diameter << ")");
    std::error_code ec;
    const auto space = fs::space(fs::path(stem).parent_path().empty() ? fs::path(".") : fs::path(stem).parent_path(), ec);
    SINTER_VERIFY(ec || double(space.available) > 1.05 * bytes, IoError,
                  "voxel image needs " << bytes / 1e9 << " GB but only " << double(space.available) / 1e9
                                       << " GB are free next to " << stem);
    VoxelImageWriter writer(stem + ".labels", g, mats, opt.exports.formats, opt.exports.level_set);
    image = build_voxel_image(whole, mats, g, opt.exports.level_set, &writer);
    const VoxelImageSummary& sum = *image;
    writer.finish(sum);
    for (const auto& f : writer.files()) files.push_back(f);
    std::snprintf(b, sizeof b,
                  "  voxel image %d x %d x %d (voxel %.4g um): porosity %.4f, surface %.4f 1/um (faces x 2/3)%s, "
                  "took %.2f s\n",
                  g.nx, g.ny, g.nz, voxel * 1e6, sum.porosity, sum.surface_faces * 1e-6,
                  opt.exports.level_set ? (", " + std::to_string(sum.surface_levelset * 1e-6) + " 1/um (level set)").c_str()
                                        : "",
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count());
    out += b;
  }
  for (const auto& f : write_analysis_record(stem, rep, mats, src, image ? &*image : nullptr)) files.push_back(f);
  const std::string fig_args = "snapshot " + quoted(stem);
  if (opt.figures && opt.exports.figures &&
      (opt.jobs ? opt.jobs->start(fig_args, stem) : run_figure_script(fig_args, true))) {
    files.push_back(stem + ".profile.png");
    files.push_back(stem + ".section.png");
    files.push_back(stem + ".section_coordination.png");
  }
  out += "  wrote " + std::to_string(files.size()) + " files: " + stem + ".*\n";
  return out;
}
}  // namespace

void collect_run(const std::string& folder, const std::string& csv_path, const AnalyzeOptions& opt) {
  collect_series(folder, csv_path);
  series_figure(csv_path, opt);
}

void series_figure(const std::string& csv_path, const AnalyzeOptions& opt) {
  if (opt.figures && opt.exports.figures) run_figure_script("series " + quoted(csv_path), true);
}

}  // namespace sinter
