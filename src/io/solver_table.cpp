#include "io/solver_table.hpp"

#include "solvers/backend_registry.hpp"

namespace sinter {

namespace {
/// A TOML section as the registry's option parsers see it.
class TomlSolverKeys final : public SolverKeys {
 public:
  explicit TomlSolverKeys(TomlSection& t) : t_(t) {}
  bool has(const std::string& key) const override { return t_.has(key); }
  double number(const std::string& key, double def) override { return t_.number(key, def); }
  long integer(const std::string& key, long def) override { return t_.integer(key, def); }
  std::string string(const std::string& key, const std::string& def) override { return t_.string(key, def); }
  bool boolean(const std::string& key, bool def) override { return t_.boolean(key, def); }
  std::string choice(const std::string& key, const std::string& def, const std::vector<std::string>& allowed) override {
    return t_.choice(key, def, allowed);
  }
  [[noreturn]] void fail(const std::string& key, const std::string& msg) const override { t_.fail(key, msg); }

 private:
  TomlSection& t_;
};
}  // namespace

void parse_solver_table(TomlSection& so, SolverOptions& opts) {
  TomlSolverKeys keys(so);
  parse_solver_options(keys, opts);
}

}  // namespace sinter
