#pragma once
// A small JSON value and writer for run summaries (summary.json). Objects keep insertion
// order so the file reads in the order the code filled it. Doubles are written with 17
// significant digits, which round-trips every finite double; NaN and infinities have no JSON
// spelling and are written as null.
#include <concepts>
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

namespace lpm {

class JsonValue {
 public:
  using Array = std::vector<JsonValue>;
  using Object = std::vector<std::pair<std::string, JsonValue>>;

  JsonValue() = default;  // null
  JsonValue(std::nullptr_t) {}
  JsonValue(bool b) : value_(b) {}
  // Any integer type except bool; throws std::out_of_range beyond int64.
  template <std::integral T>
    requires(!std::same_as<T, bool>)
  JsonValue(T i) : value_(checked_int64(i)) {}
  JsonValue(double d) : value_(d) {}
  JsonValue(const char* s) : value_(std::string(s)) {}
  JsonValue(std::string_view s) : value_(std::string(s)) {}
  JsonValue(std::string s) : value_(std::move(s)) {}
  JsonValue(Array a) : value_(std::move(a)) {}
  JsonValue(Object o) : value_(std::move(o)) {}

  static JsonValue array() { return JsonValue(Array{}); }
  static JsonValue object() { return JsonValue(Object{}); }

  bool is_null() const { return std::holds_alternative<std::nullptr_t>(value_); }
  bool is_array() const { return std::holds_alternative<Array>(value_); }
  bool is_object() const { return std::holds_alternative<Object>(value_); }

  // Object member access: returns the member named `key`, appending a null one if absent.
  // A null value becomes an empty object first. Throws std::logic_error on other types.
  JsonValue& operator[](std::string_view key);
  // Appends to an array; a null value becomes an empty array first.
  void push_back(JsonValue v);

  using Variant = std::variant<std::nullptr_t, bool, std::int64_t, double, std::string, Array, Object>;
  const Variant& variant() const { return value_; }

 private:
  template <std::integral T>
  static std::int64_t checked_int64(T i) {
    if (!std::in_range<std::int64_t>(i)) throw std::out_of_range("integer does not fit JSON int64");
    return static_cast<std::int64_t>(i);
  }

  Variant value_ = nullptr;
};

// indent > 0: one member or element per line, indented by `indent` spaces per level;
// indent <= 0: everything on one line with no spaces.
std::string to_json(const JsonValue& value, int indent = 2);

// The quoted, escaped JSON spelling of `s` (UTF-8 passes through unchanged).
std::string json_quote(std::string_view s);

// Writes to_json(value) plus a final newline to `path` atomically (temporary file + rename).
void write_json_file(const std::filesystem::path& path, const JsonValue& value);

}  // namespace lpm
