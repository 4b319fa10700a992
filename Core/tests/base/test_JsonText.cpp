// SPDX-License-Identifier: BSD-3-Clause
// The strict JSON layer: positions, duplicate keys, depth, number range.
#include "imu/base/JsonText.h"

#include <gtest/gtest.h>

#include <string>

namespace
{
using imu::jsontext::parse;
using imu::jsontext::ParseError;

ParseError errorOf(const std::string& text, std::size_t depth = imu::jsontext::DefaultMaxDepth)
{
  try
  {
    parse(text, depth);
  }
  catch (const ParseError& e)
  {
    return e;
  }
  ADD_FAILURE() << "accepted: " << text.substr(0, 80);
  return ParseError(0, 0, "");
}

TEST(JsonText, ParsesWhatNlohmannParsesAndRecordsKeyPositions)
{
  const std::string text =
    "{\n  \"a\": 1,\n  \"b\": {\"c\": [1, 2.5, \"x\", null, true]},\n  \"d~/e\": -3\n}\n";
  const auto doc = parse(text);
  EXPECT_EQ(doc.value, nlohmann::json::parse(text));
  ASSERT_EQ(doc.keys.count("/a"), 1u);
  EXPECT_EQ(doc.keys.at("/a").line, 2u);
  EXPECT_EQ(doc.keys.at("/a").column, 3u);
  EXPECT_EQ(doc.keys.at("/b/c").line, 3u);
  EXPECT_EQ(doc.keys.at("/b/c").column, 9u);
  EXPECT_EQ(doc.keys.at("/d~0~1e").line, 4u);
  EXPECT_EQ(doc.where("/nothing").line, 1u);
  // A key with escaped quotes: its start is the opening quote.
  const auto esc = parse("{\"x\\\"y\": 1}");
  EXPECT_EQ(esc.keys.at("/x\"y").column, 2u);
}

TEST(JsonText, DuplicateKeysAreAnErrorAtTheSecondKey)
{
  const auto e = errorOf("{\n \"SamplingFrequency\": 0,\n \"SamplingFrequency\": 250\n}");
  EXPECT_EQ(e.line(), 3u);
  EXPECT_EQ(e.column(), 2u);
  EXPECT_NE(e.message().find("appears twice"), std::string::npos) << e.what();
  EXPECT_NE(e.message().find("line 2"), std::string::npos) << e.what();
  // The same key in two different objects is fine.
  EXPECT_NO_THROW(parse("{\"a\": {\"k\": 1}, \"b\": {\"k\": 2}}"));
  const auto nested = errorOf("{\"s\": {\"pelvis\": {}, \"pelvis\": {}}}");
  EXPECT_EQ(nested.column(), 22u);
}

TEST(JsonText, NumbersOutOfRangeAreAnErrorNotAnException)
{
  const auto e = errorOf("{\"offset\": [1, 1e400, 2]}");
  EXPECT_EQ(e.line(), 1u);
  EXPECT_NE(e.message().find("1e400"), std::string::npos) << e.what();
  EXPECT_NE(e.message().find("range"), std::string::npos) << e.what();
  EXPECT_NO_THROW(
    parse("[1.7976931348623157e308, 5e-324, -0.0, 1e-400]")); // 1e-400 underflows to 0
}

TEST(JsonText, NestingIsBounded)
{
  std::string deep(80000, '[');
  deep += "1" + std::string(80000, ']');
  const auto e = errorOf("{\"SamplingFrequency\": " + deep + "}");
  EXPECT_EQ(e.line(), 1u);
  EXPECT_EQ(e.column(), 22u + 64u);
  EXPECT_NE(e.message().find("nested deeper than 64"), std::string::npos) << e.what();
  std::string ok = std::string(63, '[') + std::string(63, ']');
  EXPECT_NO_THROW(parse(ok));
  EXPECT_THROW(parse(std::string(65, '[') + std::string(65, ']')), ParseError);
  EXPECT_THROW(parse("[[1]]", 1), ParseError);
}

TEST(JsonText, SyntaxErrorsHavePositions)
{
  const auto e = errorOf("{\n  \"a\": 1,\n  \"b\" 2\n}");
  EXPECT_EQ(e.line(), 3u);
  EXPECT_NE(e.message().find("syntax"), std::string::npos) << e.what();
  EXPECT_THROW(parse(""), ParseError);
  EXPECT_THROW(parse("{} x"), ParseError);
  EXPECT_THROW(parse("{\"a\": 1,}"), ParseError);
  EXPECT_THROW(parse(std::string("{\"a\": \"\xff\"}")), ParseError); // not UTF-8
}

TEST(JsonText, SyntaxErrorMessagesAreBoundedAndPrintable)
{
  // Fuzzing finding F1: the token nlohmann read (up to the whole file) went
  // into the message raw.
  const auto e = errorOf("{\"a\": \"" + std::string(600, 'x') + "\x01\"}");
  EXPECT_LT(e.message().size(), 300u) << e.message();
  EXPECT_NE(e.message().find("syntax error"), std::string::npos) << e.message();
  for (unsigned char c : e.message())
  {
    EXPECT_TRUE(c >= 0x20 && c < 0x7F) << "unprintable byte " << int(c) << " in " << e.message();
  }
}

TEST(JsonText, DescribeIsBoundedAndNeverRecurses)
{
  nlohmann::json deep = nlohmann::json::array();
  nlohmann::json* at = &deep;
  for (int i = 0; i < 1000; ++i)
  {
    at->push_back(nlohmann::json::array());
    at = &at->back();
  }
  EXPECT_EQ(imu::jsontext::describe(deep), "an array (1 values)");
  EXPECT_EQ(imu::jsontext::describe(nlohmann::json(std::string(100, 'x'))).size(),
    12u + 40u + 3u + 1u); // the string "...40..."
  EXPECT_EQ(imu::jsontext::describe(nlohmann::json(2.5)), "the number 2.5");
}
} // namespace
