// The manager's checks of a survey answer (host/protocol/survey_check.h): the histogram of
// contract §2.1 is taken only as asked, at its exact size, counting no more values than the
// volume has points and spanning the ranges' own range.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "host/protocol/survey_check.h"

namespace bc::protocol {
namespace {

// A 5^3 volume (125 points) at brick size 4: one brick, range [0, 10].
struct Answer {
  BrickGrid grid{{5, 5, 5}, 4};
  SurveyResult m;
  std::vector<std::byte> ranges = encode_ranges({{0, 10, false, false}});
  std::vector<std::byte> levels;  // contract §13: each level's ranges, level 1 first
  ValueHistogram h;
  Answer() {
    m.id = 1;
    m.has_ranges = m.has_histogram = true;
    m.bricks = 1;
    h.lo = 0;
    h.hi = 10;
    h.counts[0] = 100;
    h.counts[255] = 25;
  }
  SurveyCheck check(const SurveyWants& w = {false, true, true}) const {
    const auto hist = m.has_histogram ? encode_histogram(h) : std::vector<std::byte>{};
    return check_survey_result(m, ranges, hist, levels, w, grid);
  }
};

TEST(SurveyCheck, AHistogramThatFitsItsRangesIsTaken) {
  const Answer a;
  const SurveyCheck c = a.check();
  ASSERT_TRUE(c.answer) << c.error;
  ASSERT_TRUE(c.answer->histogram);
  EXPECT_EQ(*c.answer->histogram, a.h);
}

TEST(SurveyCheck, AHistogramCountingMoreThanTheVolumesPointsIsRefused) {
  Answer a;
  a.h.counts[1] = 1;  // 126 values in 125 points
  EXPECT_NE(a.check().error.find("more values than the volume's grid points"), std::string::npos) << a.check().error;
  a.h.counts[1] = ~std::uint64_t{0};  // a sum that would wrap round
  EXPECT_FALSE(a.check().answer);
}

TEST(SurveyCheck, AHistogramOverAnotherRangeOrNotAskedForIsRefused) {
  Answer a;
  a.h.hi = 11;
  EXPECT_NE(a.check().error.find("not the brick ranges' finite range"), std::string::npos) << a.check().error;
  a.h.hi = 10;
  EXPECT_NE(a.check({false, true, false}).error.find("does not answer what was asked"), std::string::npos);
  a.h.hi = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(a.check().answer);
}

TEST(SurveyCheck, AFrameNotAskedForMustBeEmpty) {
  Answer a;
  a.m.has_histogram = false;
  const auto junk = encode_histogram(a.h);
  EXPECT_NE(check_survey_result(a.m, a.ranges, junk, {}, {false, true, false}, a.grid).error.find("not asked for"),
            std::string::npos);
  a.levels = a.ranges;
  EXPECT_NE(a.check({false, true, false}).error.find("level ranges that were not asked for"), std::string::npos);
}

TEST(SurveyCheck, EachLevelAskedForHasOneRangePerBrickAndNoOtherCount) {
  Answer a;
  a.m.has_histogram = false;
  a.m.levels = 2;
  a.levels = encode_ranges({{1, 9, false, false}});
  const auto second = encode_ranges({{2, 8, false, false}});
  a.levels.insert(a.levels.end(), second.begin(), second.end());
  const SurveyCheck c = a.check({false, true, false, 2});
  ASSERT_TRUE(c.answer) << c.error;
  ASSERT_EQ(c.answer->level_ranges.size(), 2u);
  EXPECT_EQ(c.answer->level_ranges[1][0].lo, 2);
  EXPECT_NE(a.check({false, true, false, 1}).error.find("does not answer what was asked"), std::string::npos);
  a.levels.pop_back();
  EXPECT_NE(a.check({false, true, false, 2}).error.find("level ranges of 33 bytes, not 34 (2 levels)"),
            std::string::npos)
      << a.check({false, true, false, 2}).error;
  a.levels = encode_ranges({{1, 9, false, false}, {std::nan(""), 1, false, false}});
  EXPECT_NE(a.check({false, true, false, 2}).error.find("malformed ranges of level 2"), std::string::npos)
      << a.check({false, true, false, 2}).error;
}

}  // namespace
}  // namespace bc::protocol
