#pragma once
/// Strict, typed access to a parsed TOML file: every error names the file, line and key, and keys
/// that were never read are reported as unknown.
#include <set>
#include <string>
#include <toml++/toml.h>
#include <vector>

#include "core/error.hpp"

namespace sinter {

/// A view of one TOML table with its dotted path, recording which keys were read.
class TomlSection {
 public:
  /// warnings: where warn() appends its lines (nullptr: they go nowhere); sub-tables share it.
  TomlSection(const toml::table* t, std::string path, std::string file, int line,
              std::vector<std::string>* warnings = nullptr)
      : t_(t), path_(std::move(path)), file_(std::move(file)), line_(line), warnings_(warnings) {}

  bool has(const std::string& key) const { return t_ && t_->contains(key); }
  double number(const std::string& key, double def) { return number_impl(key, &def); }
  double number(const std::string& key) { return number_impl(key, nullptr); }
  long integer(const std::string& key, long def) { return integer_impl(key, &def); }
  long integer(const std::string& key) { return integer_impl(key, nullptr); }
  std::string string(const std::string& key, const std::string& def) { return string_impl(key, &def); }
  std::string string(const std::string& key) { return string_impl(key, nullptr); }
  bool boolean(const std::string& key, bool def);
  /// A string that must be one of `allowed`.
  std::string choice(const std::string& key, const std::string& def, const std::vector<std::string>& allowed);
  /// An array of numbers (empty if absent).
  std::vector<double> numbers(const std::string& key);
  /// An array of strings (empty if absent).
  std::vector<std::string> strings(const std::string& key);
  /// Sub-table (absent → an empty section).
  TomlSection table(const std::string& key);
  /// Array of tables.
  std::vector<TomlSection> tables(const std::string& key);

  /// Throws InputError "file:line: key 'path.key': msg".
  [[noreturn]] void fail(const std::string& key, const std::string& msg) const;
  /// Records the warning "file:line: key 'path.key': warning: msg" (the run goes on).
  void warn(const std::string& key, const std::string& msg) const;
  /// Throws for the first key of this table that was never read (call once per section when done).
  void check_unknown() const;
  int line_of(const std::string& key) const;
  std::string qualified(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

 private:
  double number_impl(const std::string& key, const double* def);
  long integer_impl(const std::string& key, const long* def);
  std::string string_impl(const std::string& key, const std::string* def);
  const toml::node* get(const std::string& key);
  const toml::table* t_;
  std::string path_, file_;
  int line_;
  std::vector<std::string>* warnings_;
  std::set<std::string> used_;
};

}  // namespace sinter
