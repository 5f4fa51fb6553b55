// summary.json's writer: strings escaped as RFC 8259 asks, numbers that read back to the same
// double, non-finite numbers as null.
#include "sable/io/json_writer.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <limits>
#include <string>

namespace sable {
namespace {

TEST(JsonWriter, QuotesBackslashesAndControlCharactersAreEscaped) {
  EXPECT_EQ(json_string("a\"b\\c"), "\"a\\\"b\\\\c\"");
  EXPECT_EQ(json_string("line\nnext\ttab"), "\"line\\nnext\\ttab\"");
  EXPECT_EQ(json_string(std::string("\x01", 1)), "\"\\u0001\"");
  EXPECT_EQ(json_string("grès"), "\"grès\"") << "UTF-8 passes through";
}

TEST(JsonWriter, NumbersReadBackToTheSameDoubleAndNonFiniteOnesAreNull) {
  const double v = 0.1 + 0.2;
  const std::string text = JsonObject().add("v", v).text();
  const auto at = text.find(": ") + 2;
  EXPECT_EQ(std::strtod(text.c_str() + at, nullptr), v) << text;
  EXPECT_NE(JsonObject().add("x", std::numeric_limits<double>::infinity()).text().find("\"x\": null"), std::string::npos);
  EXPECT_NE(JsonObject().add("x", std::numeric_limits<double>::quiet_NaN()).text().find("\"x\": null"), std::string::npos);
}

TEST(JsonWriter, AnObjectHasOneKeyALineSeparatedByCommas) {
  const std::string text = JsonObject().add("scene", "a\"b").add("steps", std::int64_t{300000}).add("seed", std::uint64_t{7}).text();
  EXPECT_EQ(text, "{\n  \"scene\": \"a\\\"b\",\n  \"steps\": 300000,\n  \"seed\": 7\n}\n");
  EXPECT_EQ(JsonObject().text(), "{}\n");
  EXPECT_EQ(JsonObject().add("on", true).add("off", false).text(), "{\n  \"on\": true,\n  \"off\": false\n}\n");
}

}  // namespace
}  // namespace sable
