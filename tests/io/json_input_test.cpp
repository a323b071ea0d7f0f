// JSON from outside is bounded before it is parsed, and error messages never recurse into it.
#include <gtest/gtest.h>

#include <string>

#include "host/error.h"
#include "host/io/json_input.h"

namespace bc {
namespace {

std::string nested(int depth) { return std::string(std::size_t(depth), '[') + std::string(std::size_t(depth), ']'); }

TEST(JsonInput, TwoHundredThousandNestedBracketsAreRefusedBeforeParsing) {
  try {
    parse_json_input(nested(200000), "scene.json");
    FAIL() << "parsed";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("scene.json: JSON nested deeper than 64"), std::string::npos) << e.what();
  }
}

TEST(JsonInput, NestingUpToTheLimitParses) {
  EXPECT_NO_THROW(parse_json_input(nested(kMaxJsonDepth), "x"));
  EXPECT_THROW(parse_json_input(nested(kMaxJsonDepth + 1), "x"), Error);
}

TEST(JsonInput, BracketsInsideStringsDoNotCount) {
  const std::string text = "{\"a\": \"" + std::string(1000, '[') + "\\\"]\"}";
  EXPECT_EQ(parse_json_input(text, "x")["a"].get<std::string>().size(), 1002u);
}

TEST(JsonInput, MalformedTextNamesItsSource) {
  try {
    parse_json_input("{\"a\": ", "survey message");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "survey message: not valid JSON");
  }
  EXPECT_TRUE(parse_json_or_discarded(nested(1000)).is_discarded());
}

TEST(JsonInput, BriefJsonShowsSmallValuesAndSizesOfLargeOnes) {
  EXPECT_EQ(brief_json(nlohmann::json::parse("[1,2,3]")), "[1,2,3]");
  EXPECT_EQ(brief_json(nlohmann::json::parse("[[1],[2]]")), "an array of 2 elements");
  EXPECT_EQ(brief_json(nlohmann::json::parse("{\"a\":1}")), "an object of 1 keys");
  EXPECT_LE(brief_json(std::string(10000, 'x')).size(), 120u);
}

TEST(JsonInput, BriefJsonOfInvalidUtf8IsReplacedNotThrown) {
  // Found by fuzz_scene: a --set value that is not JSON is kept as a string, raw bytes and all.
  EXPECT_NO_THROW(brief_json(std::string("\xa5")));
}

}  // namespace
}  // namespace bc
