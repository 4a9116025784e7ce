#pragma once
/// The CSV history of a run (one row per step) and the run log; both append and flush every line.
#include <cstdio>
#include <string>

namespace sinter {

/// Appends CSV rows to a file; on resume keeps only the rows up to a given step.
class HistoryWriter {
 public:
  /// Opens path; if resume_step >= 0 the rows with step > resume_step are dropped first, else the
  /// file is started anew with the header.
  HistoryWriter(const std::string& path, const std::string& header, long resume_step);
  ~HistoryWriter();
  HistoryWriter(const HistoryWriter&) = delete;
  HistoryWriter& operator=(const HistoryWriter&) = delete;
  void row(const std::string& line);

 private:
  std::FILE* f_ = nullptr;
};

/// Line-oriented log file next to the outputs (also echoed by the caller).
class LogFile {
 public:
  explicit LogFile(const std::string& path, bool append);
  ~LogFile();
  LogFile(const LogFile&) = delete;
  LogFile& operator=(const LogFile&) = delete;
  void line(const std::string& text);

 private:
  std::FILE* f_ = nullptr;
};

}  // namespace sinter
