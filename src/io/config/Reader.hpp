#pragma once
// Validated access to a TOML problem file. Every key is read through a Reader call that names
// it, documents it and checks its type and range; keys nobody read are reported as unknown.
// Errors carry file:line:col (or the --set override that supplied the value) and the key path.
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <toml++/toml.h>

namespace lpm {

struct ConfigError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// One resolved key, for `lpm check` and the snapshot metadata.
struct ResolvedKey {
  std::string path;
  std::string value;
  std::string doc;
  bool defaulted = false;
};

class ConfigReader {
 public:
  // Parses the file and applies overrides of the form "section.key=value" (value in TOML syntax;
  // a bare word is taken as a string). Throws ConfigError.
  ConfigReader(std::string file_path, std::string text, const std::vector<std::string>& overrides);

  const std::string& file() const { return file_; }
  const std::string& text() const { return text_; }
  const toml::table& root() const { return root_; }

  // Location of a node: "file:line:col" or "--set a.b=v".
  std::string where(const std::string& path, const toml::node* node) const;
  [[noreturn]] void fail(const std::string& path, const toml::node* node, const std::string& message) const;

  void mark_used(const std::string& path) { used_.insert(path); }
  void record(const std::string& path, std::string value, std::string doc, bool defaulted) {
    resolved_.push_back({path, std::move(value), std::move(doc), defaulted});
  }
  // Throws on the first key (in file order) that no reader consumed.
  void reject_unknown_keys() const;

  const std::vector<ResolvedKey>& resolved() const { return resolved_; }

 private:
  std::string file_, text_;
  toml::table root_;
  std::map<std::string, std::string> overrides_;  // path -> original "--set" text
  std::set<std::string> used_;
  std::vector<ResolvedKey> resolved_;
};

// A view of one table of the file, through which keys are read.
class Section {
 public:
  Section(ConfigReader& reader, const toml::table* table, std::string path)
      : r_(&reader), t_(table), path_(std::move(path)) {}

  const std::string& path() const { return path_; }
  bool present() const { return t_ != nullptr; }
  bool has(const std::string& key) const { return t_ && t_->get(key); }
  std::string key_path(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  [[noreturn]] void fail(const std::string& key, const std::string& message) const;

  double number(const std::string& key, const std::string& doc) const;
  double number(const std::string& key, double fallback, const std::string& doc) const;
  std::optional<double> optional_number(const std::string& key, const std::string& doc) const;
  long integer(const std::string& key, const std::string& doc) const;
  long integer(const std::string& key, long fallback, const std::string& doc) const;
  bool boolean(const std::string& key, bool fallback, const std::string& doc) const;
  std::string string(const std::string& key, const std::string& doc) const;
  std::string string(const std::string& key, const std::string& fallback, const std::string& doc) const;
  // A string that must be one of `choices`.
  std::string choice(const std::string& key, const std::vector<std::string>& choices, const std::string& fallback,
                     const std::string& doc) const;
  std::string choice(const std::string& key, const std::vector<std::string>& choices, const std::string& doc) const;
  std::vector<double> numbers(const std::string& key, const std::string& doc) const;
  std::optional<std::vector<double>> optional_numbers(const std::string& key, const std::string& doc) const;
  std::vector<std::string> strings(const std::string& key, const std::vector<std::string>& fallback,
                                   const std::string& doc) const;

  // Range checks on a value already read from `key`.
  void require(bool ok, const std::string& key, const std::string& message) const {
    if (!ok) fail(key, message);
  }

  Section table(const std::string& key) const;           // empty Section if absent
  Section required_table(const std::string& key) const;  // error if absent
  std::vector<Section> tables(const std::string& key) const;  // array of tables
  // Table given either as a string (shorthand for {type = "..."}) or a table; returns the table.
  const toml::node* node(const std::string& key) const;

 private:
  const toml::node* get(const std::string& key) const;
  ConfigReader* r_;
  const toml::table* t_;
  std::string path_;
};

}  // namespace lpm
