#include "io/config/Reader.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <sstream>

namespace lpm {
namespace {

// A number node's value as a double. toml++'s value<double>() refuses integers that a double does
// not hold exactly (above 2^53), which left an empty optional; such a literal is taken as the
// nearest double, as a floating-point literal would be.
double number_value(const toml::node& n) {
  if (const auto* i = n.as_integer()) return static_cast<double>(i->get());
  return n.as_floating_point()->get();
}

std::vector<std::string> split_path(const std::string& path) {
  std::vector<std::string> parts;
  std::string cur;
  for (char c : path) {
    if (c == '.') {
      parts.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  parts.push_back(cur);
  for (const auto& p : parts)
    if (p.empty()) throw ConfigError(fmt::format("--set {}: empty key in the path", path));
  return parts;
}

bool is_index(const std::string& s) {
  return !s.empty() && s.find_first_not_of("0123456789") == std::string::npos;
}

std::string node_text(const toml::node& n) {
  std::ostringstream os;
  if (auto* s = n.as_string()) {
    os << '"' << s->get() << '"';
  } else {
    n.visit([&](const auto& v) { os << v; });
  }
  std::string out = os.str();
  for (auto& c : out)
    if (c == '\n') c = ' ';
  return out;
}

const char* type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string: return "string";
    case toml::node_type::integer: return "integer";
    case toml::node_type::floating_point: return "float";
    case toml::node_type::boolean: return "boolean";
    case toml::node_type::array: return "array";
    case toml::node_type::table: return "table";
    default: return "date/time";
  }
}

// Inserts `value` at `path`, creating tables on the way; numeric segments index arrays.
void assign(toml::table& root, const std::vector<std::string>& parts, toml::node&& value, const std::string& text) {
  toml::node* cur = &root;
  for (std::size_t k = 0; k + 1 < parts.size(); ++k) {
    const std::string& p = parts[k];
    if (auto* t = cur->as_table()) {
      auto* next = t->get(p);
      if (!next) next = &t->insert_or_assign(p, toml::table{}).first->second;
      cur = next;
    } else if (auto* a = cur->as_array(); a && is_index(p)) {
      const std::size_t i = p.size() > 9 ? a->size() : std::stoul(p);
      if (i >= a->size()) throw ConfigError(fmt::format("--set {}: index {} out of range (array has {} entries)", text, p, a->size()));
      cur = a->get(i);
    } else {
      throw ConfigError(fmt::format("--set {}: '{}' is not a table", text, p));
    }
  }
  auto* t = cur->as_table();
  if (!t) throw ConfigError(fmt::format("--set {}: parent of '{}' is not a table", text, parts.back()));
  value.visit([&](auto&& v) { t->insert_or_assign(parts.back(), std::move(v)); });
}

}  // namespace

ConfigReader::ConfigReader(std::string file_path, std::string text, const std::vector<std::string>& overrides)
    : file_(std::move(file_path)), text_(std::move(text)) {
  try {
    root_ = toml::parse(text_, file_);
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    throw ConfigError(fmt::format("{}:{}:{}: TOML syntax error: {}", file_, b.line, b.column, e.description()));
  }
  for (const auto& ov : overrides) {
    const auto eq = ov.find('=');
    if (eq == std::string::npos || eq == 0)
      throw ConfigError(fmt::format("--set {}: expected section.key=value", ov));
    // One value per --set: TOML would take a second line as more keys (and its text was dropped).
    if (ov.find_first_of("\n\r") != std::string::npos)
      throw ConfigError(fmt::format("--set {}: a value must be one line", ov.substr(0, eq)));
    const std::string path = ov.substr(0, eq);
    const std::string value = ov.substr(eq + 1);
    toml::table parsed;
    try {
      parsed = toml::parse("v = " + value);
    } catch (const toml::parse_error&) {
      parsed = toml::table{{"v", value}};  // a bare word is a string
    }
    assign(root_, split_path(path), std::move(*parsed.get("v")), ov);
    overrides_[path] = ov;
  }
}

std::string ConfigReader::where(const std::string& path, const toml::node* node) const {
  // An override of this key or of a parent table wins.
  for (std::string p = path;;) {
    if (auto it = overrides_.find(p); it != overrides_.end()) return "--set " + it->second;
    const auto dot = p.rfind('.');
    if (dot == std::string::npos) break;
    p = p.substr(0, dot);
  }
  if (node && node->source().begin) {
    return fmt::format("{}:{}:{}", file_, node->source().begin.line, node->source().begin.column);
  }
  return file_;
}

void ConfigReader::fail(const std::string& path, const toml::node* node, const std::string& message) const {
  throw ConfigError(fmt::format("{}: {}: {}", where(path, node), path, message));
}

void ConfigReader::reject_unknown_keys() const {
  struct Unknown {
    std::string path;
    const toml::node* node;
  };
  std::vector<Unknown> unknown;
  std::function<void(const toml::node&, const std::string&)> walk = [&](const toml::node& n, const std::string& path) {
    if (!path.empty() && !used_.count(path)) {
      unknown.push_back({path, &n});
      return;
    }
    if (auto* t = n.as_table()) {
      for (const auto& [k, v] : *t) walk(v, path.empty() ? std::string(k.str()) : path + "." + std::string(k.str()));
    } else if (auto* a = n.as_array(); a && a->is_array_of_tables()) {
      for (std::size_t i = 0; i < a->size(); ++i) walk(*a->get(i), path + "." + std::to_string(i));
    }
  };
  walk(root_, "");
  if (unknown.empty()) return;
  auto first = unknown.front();
  for (const auto& u : unknown) {
    const auto& a = u.node->source().begin;
    const auto& b = first.node->source().begin;
    if (a && (!b || a.line < b.line || (a.line == b.line && a.column < b.column))) first = u;
  }
  fail(first.path, first.node, "unknown key (see README, 'Problem file keys')");
}

// ---------------------------------------------------------------------------------------------

const toml::node* Section::get(const std::string& key) const {
  if (!t_) return nullptr;
  const toml::node* n = t_->get(key);
  if (n) r_->mark_used(key_path(key));
  return n;
}

const toml::node* Section::node(const std::string& key) const { return get(key); }

void Section::fail(const std::string& key, const std::string& message) const {
  const toml::node* n = t_ ? t_->get(key) : nullptr;
  r_->fail(key_path(key), n ? n : t_, message);
}

namespace {
[[noreturn]] void missing(const ConfigReader& r, const Section& s, const toml::table* t, const std::string& key) {
  r.fail(s.key_path(key), t, "missing required key");
}
}  // namespace

double Section::number(const std::string& key, const std::string& doc) const {
  auto v = optional_number(key, doc);
  if (!v) missing(*r_, *this, t_, key);
  return *v;
}

double Section::number(const std::string& key, double fallback, const std::string& doc) const {
  if (!has(key)) {
    r_->record(key_path(key), fmt::format("{}", fallback), doc, true);
    return fallback;
  }
  return *optional_number(key, doc);
}

std::optional<double> Section::optional_number(const std::string& key, const std::string& doc) const {
  const toml::node* n = get(key);
  if (!n) return std::nullopt;
  if (!n->is_number()) fail(key, fmt::format("expected a number, got {} {}", type_name(*n), node_text(*n)));
  const double v = number_value(*n);
  if (!std::isfinite(v)) fail(key, "must be finite");
  r_->record(key_path(key), node_text(*n), doc, false);
  return v;
}

long Section::integer(const std::string& key, const std::string& doc) const {
  const toml::node* n = get(key);
  if (!n) missing(*r_, *this, t_, key);
  if (!n->is_integer()) fail(key, fmt::format("expected an integer, got {} {}", type_name(*n), node_text(*n)));
  r_->record(key_path(key), node_text(*n), doc, false);
  return static_cast<long>(n->as_integer()->get());
}

long Section::integer(const std::string& key, long fallback, const std::string& doc) const {
  if (!has(key)) {
    r_->record(key_path(key), std::to_string(fallback), doc, true);
    return fallback;
  }
  return integer(key, doc);
}

bool Section::boolean(const std::string& key, bool fallback, const std::string& doc) const {
  const toml::node* n = get(key);
  if (!n) {
    r_->record(key_path(key), fallback ? "true" : "false", doc, true);
    return fallback;
  }
  if (!n->is_boolean()) fail(key, fmt::format("expected true or false, got {} {}", type_name(*n), node_text(*n)));
  r_->record(key_path(key), node_text(*n), doc, false);
  return n->as_boolean()->get();
}

std::string Section::string(const std::string& key, const std::string& doc) const {
  const toml::node* n = get(key);
  if (!n) missing(*r_, *this, t_, key);
  if (!n->is_string()) fail(key, fmt::format("expected a string, got {} {}", type_name(*n), node_text(*n)));
  r_->record(key_path(key), node_text(*n), doc, false);
  return n->as_string()->get();
}

std::string Section::string(const std::string& key, const std::string& fallback, const std::string& doc) const {
  if (!has(key)) {
    r_->record(key_path(key), '"' + fallback + '"', doc, true);
    return fallback;
  }
  return string(key, doc);
}

namespace {
std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "\"" : ", \"") + x + "\"";
  return s;
}
}  // namespace

std::string Section::choice(const std::string& key, const std::vector<std::string>& choices,
                            const std::string& fallback, const std::string& doc) const {
  const std::string v = string(key, fallback, doc + " One of: " + join(choices) + ".");
  if (std::find(choices.begin(), choices.end(), v) == choices.end())
    fail(key, fmt::format("\"{}\" is not one of {}", v, join(choices)));
  return v;
}

std::string Section::choice(const std::string& key, const std::vector<std::string>& choices,
                            const std::string& doc) const {
  const std::string v = string(key, doc + " One of: " + join(choices) + ".");
  if (std::find(choices.begin(), choices.end(), v) == choices.end())
    fail(key, fmt::format("\"{}\" is not one of {}", v, join(choices)));
  return v;
}

std::optional<std::vector<double>> Section::optional_numbers(const std::string& key, const std::string& doc) const {
  const toml::node* n = get(key);
  if (!n) return std::nullopt;
  std::vector<double> out;
  if (n->is_number()) {
    out.push_back(number_value(*n));  // a scalar is an array of one (1D convenience)
  } else if (auto* a = n->as_array()) {
    for (const auto& e : *a) {
      if (!e.is_number()) fail(key, fmt::format("expected an array of numbers, found {} {}", type_name(e), node_text(e)));
      out.push_back(number_value(e));
    }
  } else {
    fail(key, fmt::format("expected an array of numbers, got {} {}", type_name(*n), node_text(*n)));
  }
  for (double v : out)
    if (!std::isfinite(v)) fail(key, "entries must be finite");
  r_->record(key_path(key), node_text(*n), doc, false);
  return out;
}

std::vector<double> Section::numbers(const std::string& key, const std::string& doc) const {
  auto v = optional_numbers(key, doc);
  if (!v) missing(*r_, *this, t_, key);
  return *v;
}

std::vector<std::string> Section::strings(const std::string& key, const std::vector<std::string>& fallback,
                                          const std::string& doc) const {
  const toml::node* n = get(key);
  if (!n) {
    r_->record(key_path(key), fmt::format("[{}]", join(fallback)), doc, true);
    return fallback;
  }
  std::vector<std::string> out;
  auto* a = n->as_array();
  if (!a) fail(key, fmt::format("expected an array of strings, got {} {}", type_name(*n), node_text(*n)));
  for (const auto& e : *a) {
    if (!e.is_string()) fail(key, fmt::format("expected an array of strings, found {} {}", type_name(e), node_text(e)));
    out.push_back(e.as_string()->get());
  }
  r_->record(key_path(key), node_text(*n), doc, false);
  return out;
}

Section Section::table(const std::string& key) const {
  const toml::node* n = get(key);
  if (!n) return Section(*r_, nullptr, key_path(key));
  if (!n->is_table()) fail(key, fmt::format("expected a table, got {} {}", type_name(*n), node_text(*n)));
  return Section(*r_, n->as_table(), key_path(key));
}

Section Section::required_table(const std::string& key) const {
  if (!has(key)) r_->fail(key_path(key), t_, fmt::format("missing required section [{}]", key_path(key)));
  return table(key);
}

std::vector<Section> Section::tables(const std::string& key) const {
  const toml::node* n = get(key);
  std::vector<Section> out;
  if (!n) return out;
  if (auto* t = n->as_table()) {  // a single table is an array of one
    out.emplace_back(*r_, t, key_path(key));
    return out;
  }
  auto* a = n->as_array();
  if (!a || !a->is_array_of_tables()) fail(key, "expected an array of tables ([[" + key + "]])");
  for (std::size_t i = 0; i < a->size(); ++i) {
    const std::string p = key_path(key) + "." + std::to_string(i);
    r_->mark_used(p);
    out.emplace_back(*r_, a->get(i)->as_table(), p);
  }
  return out;
}

}  // namespace lpm
