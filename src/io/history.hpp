#pragma once
/// The CSV history of a run (one row per step) and the run log; both append and flush every line.
#include <cstdio>
#include <functional>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

namespace sinter {

/// The columns of a CSV history, each declared once as a name and how to get its value: the header
/// and every row come from the same declarations, in the order they were added.
class HistoryColumns {
 public:
  /// Adds column `name`; `value()` gives its entry of each row (printed by operator<<, so integers
  /// as integers, doubles with 10 significant digits).
  template <class F>
  void add(std::string name, F value) {
    names_.push_back(std::move(name));
    values_.emplace_back([value](std::ostream& os) { os << value(); });
  }
  /// The names, comma-separated.
  std::string header() const;
  /// The current values, comma-separated (each column's value is asked for once, in column order).
  std::string row() const;
  std::size_t size() const { return names_.size(); }

 private:
  std::vector<std::string> names_;
  std::vector<std::function<void(std::ostream&)>> values_;
};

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
