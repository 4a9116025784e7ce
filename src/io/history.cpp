#include "io/history.hpp"

#include <fstream>
#include <iterator>
#include <sstream>
#include <vector>

#include "core/error.hpp"
#include "io/snapshot.hpp"

namespace sinter {

std::string HistoryColumns::header() const {
  std::string h;
  for (std::size_t k = 0; k < names_.size(); ++k) h += (k ? "," : "") + names_[k];
  return h;
}

std::string HistoryColumns::row() const {
  std::ostringstream os;
  os.precision(10);
  for (std::size_t k = 0; k < values_.size(); ++k) {
    if (k) os << ",";
    values_[k](os);
  }
  return os.str();
}

HistoryWriter::HistoryWriter(const std::string& path, const std::string& header, long resume_step) {
  if (resume_step >= 0) {
    std::ifstream in(path);
    std::string old((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    // A run killed while appending may leave a last line without its newline: it is dropped.
    if (!old.empty() && old.back() != '\n') {
      const std::size_t nl = old.find_last_of('\n');
      old.erase(nl == std::string::npos ? 0 : nl + 1);
    }
    std::istringstream lines(old);
    std::string text = header + "\n", line;
    bool first = true;
    while (std::getline(lines, line)) {
      if (first) {
        first = false;
        continue;  // old header
      }
      if (line.empty()) continue;
      const long step = std::atol(line.c_str());
      if (step <= resume_step) text += line + "\n";
    }
    write_text_atomic(path, text);
    f_ = std::fopen(path.c_str(), "a");
  } else {
    f_ = std::fopen(path.c_str(), "w");
    if (f_) std::fprintf(f_, "%s\n", header.c_str());
  }
  SINTER_VERIFY(f_, IoError, "cannot open history file " << path);
  std::fflush(f_);
}

HistoryWriter::~HistoryWriter() {
  if (f_) std::fclose(f_);
}

void HistoryWriter::row(const std::string& line) {
  std::fprintf(f_, "%s\n", line.c_str());
  SINTER_VERIFY(std::fflush(f_) == 0, IoError, "cannot write the history (disk full?)");
}

LogFile::LogFile(const std::string& path, bool append) {
  f_ = std::fopen(path.c_str(), append ? "a" : "w");
  SINTER_VERIFY(f_, IoError, "cannot open log file " << path);
}

LogFile::~LogFile() {
  if (f_) std::fclose(f_);
}

void LogFile::line(const std::string& text) {
  std::fprintf(f_, "%s\n", text.c_str());
  std::fflush(f_);
}

}  // namespace sinter
