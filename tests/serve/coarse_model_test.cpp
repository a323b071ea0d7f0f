#include <gtest/gtest.h>

#include "host/serve/coarse_model.h"

namespace bc {
namespace {

TEST(CoarseModel, BeforeAnyFrameItGuessesAQuarterImageAtTwiceTheStep) {
  const CoarseModel m(0.06);
  const auto c = m.choose();
  ASSERT_TRUE(c);
  EXPECT_EQ(c->scale, 4);
  EXPECT_EQ(c->step_factor, 2);
}

TEST(CoarseModel, AnExactFrameWithinTheBudgetNeedsNoCoarseFrame) {
  CoarseModel m(0.06);
  m.exact_frame(0.05);
  EXPECT_FALSE(m.choose());
}

TEST(CoarseModel, ChoosesTheLeastReductionPredictedWithinTheBudget) {
  CoarseModel m(0.06);
  m.exact_frame(0.4);  // no fixed cost seen yet: t = 0.4 / (s² k)
  const auto c = m.choose();
  ASSERT_TRUE(c);
  EXPECT_LE(c->predicted_s, 0.06);
  EXPECT_EQ(double(c->scale) * c->scale * c->step_factor, 8);  // 0.4 / 8 = 0.05; 0.4 / 6 does not fit
}

TEST(CoarseModel, AMeasuredFixedCostMakesTheCoarseFrameCoarser) {
  CoarseModel m(0.06);
  m.exact_frame(0.4);
  m.coarse_frame({2, 2, 0.05}, 0.1 + 0.3 / 8);  // t0 = 0.1 s: no choice can fit, the coarsest is used
  const auto c = m.choose();
  ASSERT_TRUE(c);
  EXPECT_NEAR(m.predict(8, 4), 0.1 + 0.3 / 256, 1e-9);
  EXPECT_EQ(c->scale, 8);
  EXPECT_EQ(c->step_factor, 4);
}

}  // namespace
}  // namespace bc
