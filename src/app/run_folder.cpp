#include "app/run_folder.hpp"

#include <algorithm>
#include <cstdio>

#include "app/provenance.hpp"
#include "core/error.hpp"
#include "parallel/partition.hpp"

namespace fs = std::filesystem;

namespace sinter {

OutputFolder::OutputFolder(const std::string& dir, const ProcessGroup& g) : root(dir), group(g), writer(g.writer()) {
  if (writer) create();
  group.barrier();
}

void OutputFolder::create() const {
  std::error_code ec;
  fs::create_directories(root / "snapshots", ec);
  SINTER_VERIFY(!ec, IoError, "cannot create output folder " << (root / "snapshots").string() << ": " << ec.message());
  const fs::path probe = root / ".write_test";
  std::FILE* f = std::fopen(probe.c_str(), "w");
  SINTER_VERIFY(f, IoError, "output folder " << root.string() << " is not writable");
  std::fclose(f);
  fs::remove(probe, ec);
}

fs::path OutputFolder::snapshot(int index, const std::string& what) const {
  char b[32];
  std::snprintf(b, sizeof b, "%03d_", index);
  return root / "snapshots" / (std::string(b) + what + ".h5");
}

std::vector<fs::path> OutputFolder::snapshots() const {
  std::vector<fs::path> v;
  for (const auto& e : fs::directory_iterator(root / "snapshots"))
    if (is_snapshot_name(e.path().filename().string())) v.push_back(e.path());
  std::sort(v.begin(), v.end());
  return v;
}

void OutputFolder::update_collection() const {
  std::vector<std::string> names;
  std::vector<std::size_t> n;
  std::vector<double> times;
  for (const auto& p : snapshots()) {
    if (p.filename().string().find("failed") != std::string::npos) continue;
    std::size_t count = 0;
    double time = 0.0;
    read_snapshot_header(p.string(), count, time);
    names.push_back("snapshots/" + p.filename().string());
    n.push_back(count);
    times.push_back(time);
  }
  write_collection_xdmf((root / "snapshots.xdmf").string(), names, n, times);
}

void OutputFolder::save(const fs::path& file, const StateRef& st) const {
  write_snapshot(file.string(), st.s, st.net, st.mats, st.meta, group);
  const std::size_t particles = std::size_t(whole_particles(st.s, group));  // collective for a share
  if (writer) {
    write_snapshot_xdmf(file.string(), particles, st.s.time);
    update_collection();
  }
  group.barrier();  // the snapshot is there for every rank (a reduction reads its stop)
}

void OutputFolder::save_checkpoint(const StateRef& st) const {
  write_snapshot(checkpoint().string(), st.s, st.net, st.mats, st.meta, group);
}

void OutputFolder::save_failed(const StateRef& st) const {
  if (st.s.share.active) write_snapshot(failed().string(), st.s, st.net, st.mats, st.meta, group);
  else if (writer) write_snapshot(failed().string(), st.s, st.net, st.mats, st.meta);
}

RunLog::RunLog(const OutputFolder& out, bool append, bool quiet, const CaseSettings& cs, RunRecord* record)
    : log_(out.writer ? std::make_unique<LogFile>((out.root / "log.txt").string(), append) : nullptr),
      quiet_(quiet || !out.writer) {
  if (!log_) return;
  for (const auto& line : log_header(cs, record)) note(line);
  if (record) record->add_log((out.root / "log.txt").string());
}

void RunLog::operator()(const std::string& line) {
  if (!quiet_) std::printf("%s\n", line.c_str());
  std::fflush(stdout);
  note(line);
}

void RunLog::note(const std::string& line) {
  if (log_) log_->line(line);
}

}  // namespace sinter
