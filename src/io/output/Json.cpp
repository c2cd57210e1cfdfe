#include "io/output/Json.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

#include "io/output/AtomicFile.hpp"

namespace lpm {

JsonValue& JsonValue::operator[](std::string_view key) {
  if (is_null()) value_ = Object{};
  auto* object = std::get_if<Object>(&value_);
  if (object == nullptr) throw std::logic_error("JSON member access on a value that is not an object");
  for (auto& [name, member] : *object) {
    if (name == key) return member;
  }
  object->emplace_back(std::string(key), JsonValue{});
  return object->back().second;
}

void JsonValue::push_back(JsonValue v) {
  if (is_null()) value_ = Array{};
  auto* array = std::get_if<Array>(&value_);
  if (array == nullptr) throw std::logic_error("JSON push_back on a value that is not an array");
  array->push_back(std::move(v));
}

std::string json_quote(std::string_view s) {
  std::string out;
  out.reserve(s.size() + 2);
  out += '"';
  for (const char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\b': out += "\\b"; break;
      case '\f': out += "\\f"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          out += fmt::format("\\u{:04x}", static_cast<unsigned>(static_cast<unsigned char>(c)));
        } else {
          out += c;
        }
    }
  }
  out += '"';
  return out;
}

namespace {

struct Writer {
  int indent;
  std::string out;

  void newline(int depth) {
    if (indent <= 0) return;
    out += '\n';
    out.append(static_cast<std::size_t>(depth * indent), ' ');
  }

  void write(const JsonValue& value, int depth) {
    std::visit([&](const auto& v) { write_alternative(v, depth); }, value.variant());
  }

  void write_alternative(std::nullptr_t, int) { out += "null"; }
  void write_alternative(bool b, int) { out += b ? "true" : "false"; }
  void write_alternative(std::int64_t i, int) { out += fmt::format("{}", i); }
  void write_alternative(double d, int) {
    out += std::isfinite(d) ? fmt::format("{:.17g}", d) : std::string("null");
  }
  void write_alternative(const std::string& s, int) { out += json_quote(s); }

  void write_alternative(const JsonValue::Array& array, int depth) {
    if (array.empty()) { out += "[]"; return; }
    out += '[';
    for (std::size_t k = 0; k < array.size(); ++k) {
      if (k > 0) out += ',';
      newline(depth + 1);
      write(array[k], depth + 1);
    }
    newline(depth);
    out += ']';
  }

  void write_alternative(const JsonValue::Object& object, int depth) {
    if (object.empty()) { out += "{}"; return; }
    out += '{';
    for (std::size_t k = 0; k < object.size(); ++k) {
      if (k > 0) out += ',';
      newline(depth + 1);
      out += json_quote(object[k].first);
      out += indent > 0 ? ": " : ":";
      write(object[k].second, depth + 1);
    }
    newline(depth);
    out += '}';
  }
};

}  // namespace

std::string to_json(const JsonValue& value, int indent) {
  Writer writer{indent, {}};
  writer.write(value, 0);
  return std::move(writer.out);
}

void write_json_file(const std::filesystem::path& path, const JsonValue& value) {
  write_file_atomically(path, to_json(value) + '\n');
}

}  // namespace lpm
