// The streaming JSON writer (engine/output/json_writer.hpp) against nlohmann::json, whose dump(2)
// text it replaces for `torsim forced`: the same layout, numbers that read back exactly.

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/output/json_writer.hpp"

namespace {

using torsim::engine::append_json_number;
using torsim::engine::JsonWriter;
using Json = nlohmann::ordered_json;

std::string formatted(double x) {
  std::string s;
  append_json_number(s, x);
  return s;
}

// Numbers whose shortest digits Grisu2 also finds: nlohmann's text is the reference, and it
// covers each branch of its layout (fixed with ".0", fixed with a point, 0.000ddd, exponent
// with one digit and with several, two- and three-digit exponents, signs, zeros).
TEST(JsonWriter, NumberLayoutIsNlohmanns) {
  const std::vector<double> values = {0.0,
                                      -0.0,
                                      1.0,
                                      -2.0,
                                      1000.0,
                                      123.456,
                                      0.5,
                                      0.001,
                                      1e-4,
                                      1.25e-4,
                                      1e-5,
                                      1.5e-7,
                                      1e15,
                                      9.99e14,
                                      1e16,
                                      1.5e16,
                                      1e21,
                                      -3.75e22,
                                      1e100,
                                      1e-100,
                                      1e300,
                                      2.5e-308,
                                      5e-324,
                                      0.1,
                                      1.0 / 3,
                                      2.0 / 3,
                                      1e-300,
                                      123456789012345.0,
                                      std::numeric_limits<double>::max(),
                                      std::numeric_limits<double>::min()};
  for (double x : values) EXPECT_EQ(formatted(x), Json(x).dump()) << x;
  EXPECT_EQ(formatted(std::nan("")), "null");
  EXPECT_EQ(formatted(std::numeric_limits<double>::infinity()), "null");
  EXPECT_EQ(formatted(-std::numeric_limits<double>::infinity()), "null");
}

// Every finite double reads back to itself, and is never longer than nlohmann's text (both
// print digits that round-trip; std::to_chars prints the fewest).
TEST(JsonWriter, NumbersReadBackExactly) {
  std::mt19937_64 rng(20261216);
  for (int i = 0; i < 200000; ++i) {
    // Random bit patterns cover every exponent; every fourth one a "physical" value.
    double x = std::bit_cast<double>(rng());
    if (i % 4 == 0) x = std::ldexp(static_cast<double>(rng() >> 11), -40) * (i % 8 == 0 ? -1 : 1);
    if (!std::isfinite(x)) continue;
    const std::string s = formatted(x);
    const Json parsed = Json::parse(s);
    ASSERT_TRUE(parsed.is_number_float()) << s;
    ASSERT_EQ(std::bit_cast<std::uint64_t>(parsed.get<double>()), std::bit_cast<std::uint64_t>(x))
        << s;
    const std::string reference = Json(x).dump();
    ASSERT_LE(s.size(), reference.size()) << s << " vs " << reference;
  }
}

// Nested objects and arrays, empty containers, escaped strings, booleans: the same text as
// nlohmann's dump(2) of the same document.
TEST(JsonWriter, LayoutIsDumpWithIndentTwo) {
  Json j;
  j["name"] = "a \"quoted\" name\twith tab, ümlaut";
  j["speeds"] = {300.0, 303.5, 1e-7};
  j["empty_array"] = Json::array();
  j["empty_object"] = Json::object();
  j["flag"] = false;
  j["nested"]["inner"] = {{"x", {1.0}}, {"y", Json::array()}};
  j["nested"]["z"] = true;

  JsonWriter w;
  w.begin_object();
  w.key("name");
  w.value("a \"quoted\" name\twith tab, ümlaut");
  w.key("speeds");
  const std::vector<double> speeds = {300.0, 303.5, 1e-7};
  w.numbers(speeds);
  w.key("empty_array");
  w.begin_array();
  w.end_array();
  w.key("empty_object");
  w.begin_object();
  w.end_object();
  w.key("flag");
  w.value(false);
  w.key("nested");
  w.begin_object();
  w.key("inner");
  w.begin_object();
  w.key("x");
  w.begin_array();
  w.value(1.0);
  w.end_array();
  w.key("y");
  w.numbers({});
  w.end_object();
  w.key("z");
  w.value(true);
  w.end_object();
  w.end_object();
  EXPECT_EQ(w.text(), j.dump(2));
}

// A unit conversion at the boundary: numbers(x, scale) writes x·scale.
TEST(JsonWriter, NumbersScale) {
  JsonWriter w;
  const std::vector<double> pa = {2.5e6, -1e5};
  w.numbers(pa, 1e-6);
  EXPECT_EQ(Json::parse(w.text()), Json({2.5e6 * 1e-6, -1e5 * 1e-6}));
}

}  // namespace
