// The statistics files' JSON writer: the exact layout the tools' scripts and tests read, strings
// escaped so that any text stays one valid JSON string, and misuse refused.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "molten/core/json_writer.h"

using molten::JsonWriter;

namespace {

constexpr auto kOneLine = JsonWriter::Layout::OneLine;
constexpr auto kFixed = JsonWriter::Notation::Fixed;
constexpr auto kGeneral = JsonWriter::Notation::General;

TEST(JsonWriter, LinesIndentTwoSpacesALevelAndOneLineContainersStayOnOneLine) {
  std::ostringstream out;
  JsonWriter json(out);
  json.beginObject();
  json.key("n").value(3);
  json.key("range").beginArray(kOneLine).value(0).value(16).endArray();
  json.key("rays").beginObject(kOneLine);
  json.key("camera").value(std::uint64_t(18446744073709551615u)).key("ok").value(true);
  json.endObject();
  json.key("empty").beginArray().endArray();
  json.key("list").beginArray().value("a").value("b").endArray();
  json.endObject();
  EXPECT_EQ(out.str(),
            "{\n"
            "  \"n\": 3,\n"
            "  \"range\": [0, 16],\n"
            "  \"rays\": {\"camera\": 18446744073709551615, \"ok\": true},\n"
            "  \"empty\": [],\n"
            "  \"list\": [\n"
            "    \"a\",\n"
            "    \"b\"\n"
            "  ]\n"
            "}\n");
}

TEST(JsonWriter, NumbersHaveTheAskedDigitsAndNonFiniteOnesAreNull) {
  std::ostringstream out;
  JsonWriter json(out);
  json.beginArray(kOneLine);
  json.value(0.1234567, kFixed, 6).value(2.0 / 3, kGeneral, 6).value(0.1);
  json.value(std::nan("")).value(std::numeric_limits<double>::infinity(), kFixed, 4);
  json.value(-5);
  json.endArray();
  EXPECT_EQ(out.str(), "[0.123457, 0.666667, 0.10000000000000001, null, null, -5]\n");
}

TEST(JsonWriter, AFixedLargeNumberKeepsAllItsDigits) {
  std::ostringstream out;
  JsonWriter(out).value(1e300, kFixed, 1);
  // 301 digits before the point (the double nearest 1e300 is 1.0000000000000000525...e300).
  const std::string text = out.str();
  EXPECT_EQ(text.size(), 301u + 2);
  EXPECT_EQ(text.substr(0, 18), "100000000000000005");
  EXPECT_EQ(text.substr(text.size() - 2), ".0");
}

TEST(JsonWriter, StringsAreEscaped) {
  std::ostringstream out;
  JsonWriter(out).value(std::string_view("a\"b\\c\nd\te\x01\0", 11));
  EXPECT_EQ(out.str(), R"("a\"b\\c\nd\te\u0001\u0000")");
}

TEST(JsonWriter, RefusesAKeyOutsideAnObjectAndUnbalancedEnds) {
  std::ostringstream out;
  JsonWriter array(out);
  array.beginArray();
  EXPECT_THROW(array.key("k"), std::logic_error);
  EXPECT_THROW(array.endObject(), std::logic_error);
  JsonWriter object(out);
  object.beginObject().key("k");
  EXPECT_THROW(object.endObject(), std::logic_error);  // a key without its value
}

}  // namespace
