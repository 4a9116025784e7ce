#include "io/toml_reader.hpp"

#include <cmath>
#include <sstream>

namespace sinter {

int TomlSection::line_of(const std::string& key) const {
  if (t_) {
    if (const toml::node* n = t_->get(key)) return int(n->source().begin.line);
  }
  return line_;
}

void TomlSection::fail(const std::string& key, const std::string& msg) const {
  std::ostringstream os;
  os << file_ << ":" << line_of(key) << ": key '" << qualified(key) << "': " << msg;
  throw InputError(os.str());
}

void TomlSection::warn(const std::string& key, const std::string& msg) const {
  if (!warnings_) return;
  std::ostringstream os;
  os << file_ << ":" << line_of(key) << ": key '" << qualified(key) << "': warning: " << msg;
  warnings_->push_back(os.str());
}

const toml::node* TomlSection::get(const std::string& key) {
  used_.insert(key);
  return t_ ? t_->get(key) : nullptr;
}

double TomlSection::number_impl(const std::string& key, const double* def) {
  const toml::node* n = get(key);
  if (!n) {
    if (!def) fail(key, "missing required value");
    return *def;
  }
  double v;
  if (auto f = n->as_floating_point()) v = f->get();
  else if (auto i = n->as_integer()) v = double(i->get());
  else fail(key, std::string("expected a number, got ") + std::string(toml::impl::node_type_friendly_names[int(n->type())]));
  if (!std::isfinite(v)) fail(key, "must be finite");
  return v;
}

long TomlSection::integer_impl(const std::string& key, const long* def) {
  const toml::node* n = get(key);
  if (!n) {
    if (!def) fail(key, "missing required value");
    return *def;
  }
  if (auto i = n->as_integer()) return long(i->get());
  fail(key, std::string("expected an integer, got ") + std::string(toml::impl::node_type_friendly_names[int(n->type())]));
}

std::string TomlSection::string_impl(const std::string& key, const std::string* def) {
  const toml::node* n = get(key);
  if (!n) {
    if (!def) fail(key, "missing required value");
    return *def;
  }
  if (auto s = n->as_string()) return s->get();
  fail(key, std::string("expected a string, got ") + std::string(toml::impl::node_type_friendly_names[int(n->type())]));
}

bool TomlSection::boolean(const std::string& key, bool def) {
  const toml::node* n = get(key);
  if (!n) return def;
  if (auto b = n->as_boolean()) return b->get();
  fail(key, "expected true or false");
}

std::string TomlSection::choice(const std::string& key, const std::string& def, const std::vector<std::string>& allowed) {
  std::string v = string(key, def);
  for (const auto& a : allowed)
    if (a == v) return v;
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
  fail(key, "\"" + v + "\" is not one of: " + list);
}

std::vector<double> TomlSection::numbers(const std::string& key) {
  std::vector<double> out;
  const toml::node* n = get(key);
  if (!n) return out;
  const toml::array* a = n->as_array();
  if (!a) fail(key, "expected an array of numbers");
  for (const auto& e : *a) {
    if (auto f = e.as_floating_point()) out.push_back(f->get());
    else if (auto i = e.as_integer()) out.push_back(double(i->get()));
    else fail(key, "expected an array of numbers");
  }
  return out;
}

std::vector<std::string> TomlSection::strings(const std::string& key) {
  std::vector<std::string> out;
  const toml::node* n = get(key);
  if (!n) return out;
  const toml::array* a = n->as_array();
  if (!a) fail(key, "expected an array of strings");
  for (const auto& e : *a) {
    if (auto v = e.as_string()) out.push_back(v->get());
    else fail(key, "expected an array of strings");
  }
  return out;
}

TomlSection TomlSection::table(const std::string& key) {
  const toml::node* n = get(key);
  if (n && !n->is_table()) fail(key, "expected a table [" + qualified(key) + "]");
  return TomlSection(n ? n->as_table() : nullptr, qualified(key), file_, line_of(key), warnings_);
}

std::vector<TomlSection> TomlSection::tables(const std::string& key) {
  std::vector<TomlSection> out;
  const toml::node* n = get(key);
  if (!n) return out;
  const toml::array* a = n->as_array();
  if (!a || !a->is_array_of_tables()) fail(key, "expected an array of tables [[" + qualified(key) + "]]");
  int k = 0;
  for (const auto& e : *a) {
    out.emplace_back(e.as_table(), qualified(key) + "[" + std::to_string(k++) + "]", file_,
                     int(e.source().begin.line), warnings_);
  }
  return out;
}

void TomlSection::check_unknown() const {
  if (!t_) return;
  for (const auto& kv : *t_) {
    const std::string k(kv.first.str());
    if (!used_.count(k)) {
      std::ostringstream os;
      os << file_ << ":" << kv.second.source().begin.line << ": unknown key '" << qualified(k) << "'";
      throw InputError(os.str());
    }
  }
}

}  // namespace sinter
