#include <catch2/catch.hpp>

#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>

#include "TempDir.hpp"
#include "io/output/Json.hpp"

using lpm::JsonValue;
using lpm::to_json;

TEST_CASE("json scalars are spelled exactly", "[output][json]") {
  CHECK(to_json(JsonValue()) == "null");
  CHECK(to_json(JsonValue(true)) == "true");
  CHECK(to_json(JsonValue(false)) == "false");
  CHECK(to_json(JsonValue(-3)) == "-3");
  CHECK(to_json(JsonValue(std::numeric_limits<std::int64_t>::min())) == "-9223372036854775808");
  CHECK(to_json(JsonValue(std::numeric_limits<std::int64_t>::max())) == "9223372036854775807");
  CHECK(to_json(JsonValue(std::size_t{42})) == "42");
  CHECK(to_json(JsonValue(0.1)) == "0.10000000000000001");
  CHECK(to_json(JsonValue(1.5)) == "1.5");
  CHECK(to_json(JsonValue(1e300)) == "1.0000000000000001e+300");
  CHECK(to_json(JsonValue(-0.0)) == "-0");
  CHECK(to_json(JsonValue(std::nan(""))) == "null");
  CHECK(to_json(JsonValue(std::numeric_limits<double>::infinity())) == "null");
  CHECK(to_json(JsonValue(-std::numeric_limits<double>::infinity())) == "null");
}

TEST_CASE("json integers beyond int64 are rejected", "[output][json]") {
  CHECK_THROWS_AS(JsonValue(std::numeric_limits<std::uint64_t>::max()), std::out_of_range);
}

TEST_CASE("json strings are escaped", "[output][json]") {
  CHECK(to_json(JsonValue("plain")) == "\"plain\"");
  CHECK(to_json(JsonValue("a\"b\\c/d")) == R"("a\"b\\c/d")");
  CHECK(to_json(JsonValue("line\nnext\ttab\rret\bback\fform")) ==
        R"("line\nnext\ttab\rret\bback\fform")");
  CHECK(to_json(JsonValue(std::string("\x01\x1f", 2))) == R"("\u0001\u001f")");
  CHECK(to_json(JsonValue(std::string("nul\0x", 5))) == R"("nul\u0000x")");
  // UTF-8 is valid JSON text as is.
  CHECK(to_json(JsonValue("\xc3\xa9t\xc3\xa9")) == "\"\xc3\xa9t\xc3\xa9\"");
}

TEST_CASE("json doubles round-trip through their text", "[output][json]") {
  for (const double d : {0.1, 1.0 / 3.0, std::numbers::pi, 123456789.123456789, -2.5e-310, DBL_MAX, DBL_MIN,
                         std::numeric_limits<double>::denorm_min(), 1e23}) {
    const std::string text = to_json(JsonValue(d));
    CAPTURE(text);
    CHECK(std::strtod(text.c_str(), nullptr) == d);
  }
}

TEST_CASE("json objects keep insertion order, compact and indented", "[output][json]") {
  JsonValue root;
  root["zeta"] = 1;
  root["alpha"] = JsonValue::array();
  root["alpha"].push_back(1.5);
  root["alpha"].push_back("x");
  root["alpha"].push_back(JsonValue::object());
  root["mid"]["inner"] = nullptr;
  root["empty"] = JsonValue::array();
  root["zeta"] = 2;  // updates in place, keeps its position

  CHECK(to_json(root, 0) ==
        R"({"zeta":2,"alpha":[1.5,"x",{}],"mid":{"inner":null},"empty":[]})");
  CHECK(to_json(root) ==
        "{\n"
        "  \"zeta\": 2,\n"
        "  \"alpha\": [\n"
        "    1.5,\n"
        "    \"x\",\n"
        "    {}\n"
        "  ],\n"
        "  \"mid\": {\n"
        "    \"inner\": null\n"
        "  },\n"
        "  \"empty\": []\n"
        "}");
  CHECK(to_json(root, 4).find("\n        \"x\",\n") != std::string::npos);
}

TEST_CASE("json member access on a non-object is an error", "[output][json]") {
  JsonValue array = JsonValue::array();
  CHECK_THROWS_AS(array["key"], std::logic_error);
  JsonValue number(1);
  CHECK_THROWS_AS(number.push_back(2), std::logic_error);
}

TEST_CASE("json files are written atomically", "[output][json]") {
  lpm::test::TempDir dir;
  JsonValue summary;
  summary["steps"] = 10;
  summary["ok"] = true;
  lpm::write_json_file(dir.path() / "summary.json", summary);
  CHECK(dir.entries() == std::vector<std::string>{"summary.json"});
  std::ifstream in(dir.path() / "summary.json");
  std::stringstream text;
  text << in.rdbuf();
  CHECK(text.str() == "{\n  \"steps\": 10,\n  \"ok\": true\n}\n");

  const auto missing = dir.path() / "no_such_dir" / "summary.json";
  CHECK_THROWS_WITH(lpm::write_json_file(missing, summary),
                    Catch::Contains("no_such_dir") && Catch::Contains("does not exist"));
  CHECK(dir.entries() == std::vector<std::string>{"summary.json"});
}
