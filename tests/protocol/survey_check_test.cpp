// The manager's checks of a survey answer (host/protocol/survey_check.h): the histogram of
// contract §2.1 is taken only as asked, at its exact size, counting no more values than the
// volume has points and spanning the ranges' own range.
#include <gtest/gtest.h>

#include <limits>

#include "host/protocol/survey_check.h"

namespace bc::protocol {
namespace {

// A 5^3 volume (125 points) at brick size 4: one brick, range [0, 10].
struct Answer {
  BrickGrid grid{{5, 5, 5}, 4};
  SurveyResult m;
  std::vector<std::byte> ranges = encode_ranges({{0, 10, false, false}});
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
    return check_survey_result(m, ranges, hist, w, grid);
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
  EXPECT_NE(check_survey_result(a.m, a.ranges, junk, {false, true, false}, a.grid).error.find("not asked for"),
            std::string::npos);
}

}  // namespace
}  // namespace bc::protocol
