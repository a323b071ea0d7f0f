// contract §11: the pre-integration table, entry by entry against its definition.
#include <gtest/gtest.h>

#include <cmath>

#include "host/error.h"
#include "host/render/preintegration_table.h"
#include "host/render/sampling.h"
#include "tests/render/test_scenes.h"

namespace bc {
namespace {

constexpr int M = PreintegrationTable::kSubSamples;

TEST(PreintegrationTable, ConstantTransferFunctionGivesTheSpecTwoOpacityExactly) {
  const TransferFunction tf({{0.0, 0.2, 0.6, 0.9, 0.35}});
  for (const double e : {0.25, 0.5, 1.0, 2.0, 3.7}) {
    const PreintegrationTable t(tf, e, 17);
    const double alpha = 1 - std::pow(1 - 0.35, e);  // contract §2 for the whole segment
    for (int i = 0; i < 17; ++i)
      for (int j = 0; j < 17; ++j) {
        const double* p = t.entry(i, j);
        ASSERT_NEAR(p[3], alpha, 1e-13) << "exponent " << e << " entry " << i << "," << j;
        ASSERT_NEAR(p[0], 0.2 * alpha, 1e-13);
        ASSERT_NEAR(p[2], 0.9 * alpha, 1e-13);
      }
  }
}

TEST(PreintegrationTable, DiagonalNodeIsSixtyFourCompositedSubSamples) {
  const TransferFunction tf = test::test_transfer_function();
  const int n = 33;
  const double e = 2.0;
  const PreintegrationTable t(tf, e, n);
  for (int i = 0; i < n; ++i) {
    const auto c = tf.evaluate<double>(double(i) / (n - 1));
    const double a = sampling::corrected_alpha(c[3], e / M);
    double C[3] = {0, 0, 0}, A = 0;
    for (int m = 0; m < M; ++m) {
      for (int ch = 0; ch < 3; ++ch) C[ch] += (1 - A) * a * c[ch];
      A += (1 - A) * a;
    }
    const double* p = t.entry(i, i);
    EXPECT_NEAR(p[3], A, 1e-14) << "node " << i;
    for (int ch = 0; ch < 3; ++ch) EXPECT_NEAR(p[ch], C[ch], 1e-14) << "node " << i;
    // ... which is the whole segment's §2 opacity at that scalar.
    EXPECT_NEAR(p[3], sampling::corrected_alpha(c[3], e), 1e-13) << "node " << i;
  }
}

TEST(PreintegrationTable, OffDiagonalEntryIntegratesAlongTheSegmentInItsOrder) {
  // Opacity only towards s = 1: a segment from 0 to 1 meets it last, from 1 to 0 first; the
  // opacities agree, the colour in front dominates.
  const TransferFunction tf({{0.0, 1.0, 0.0, 0.0, 0.0}, {0.5, 1.0, 0.0, 0.0, 0.2}, {1.0, 0.0, 0.0, 1.0, 0.9}});
  const PreintegrationTable t(tf, 1.5, 2);
  const double *up = t.entry(0, 1), *down = t.entry(1, 0);
  EXPECT_NEAR(up[3], down[3], 1e-14);
  EXPECT_GT(up[0], down[0]) << "red lies in front going up";
  EXPECT_GT(down[2], up[2]) << "blue lies in front going down";
  // Against the definition written out for entry (0, 1).
  double C[3] = {0, 0, 0}, A = 0;
  for (int m = 0; m < M; ++m) {
    const auto c = tf.evaluate<double>((m + 0.5) / M);
    const double a = sampling::corrected_alpha(c[3], 1.5 / M);
    for (int ch = 0; ch < 3; ++ch) C[ch] += (1 - A) * a * c[ch];
    A += (1 - A) * a;
  }
  EXPECT_NEAR(up[3], A, 1e-14);
  EXPECT_NEAR(up[0], C[0], 1e-14);
  EXPECT_NEAR(up[2], C[2], 1e-14);
}

TEST(PreintegrationTable, FullOpacityGivesAlphaOneAndNoNaN) {
  const TransferFunction tf({{0.0, 0.0, 0.0, 0.0, 0.0}, {0.5, 1.0, 1.0, 1.0, 1.0}, {0.6, 0.3, 0.2, 0.1, 1.0}});
  for (const double e : {1e-6, 0.5, 2.0, 1e3}) {
    const PreintegrationTable t(tf, e, 64);
    for (const double v : t.entries()) ASSERT_FALSE(std::isnan(v));
    EXPECT_EQ(t.entry(40, 40)[3], 1.0) << "exponent " << e;
    EXPECT_EQ(t.entry(0, 63)[3], 1.0) << "a segment crossing a = 1 is opaque, exponent " << e;
  }
}

TEST(PreintegrationTable, EntriesLieInZeroOneWithColourAtMostAlpha) {
  const TransferFunction tf = test::test_transfer_function();
  for (const double e : {0.125, 0.5, 2.0, 8.0}) {
    const PreintegrationTable t(tf, e, 128);
    for (int i = 0; i < 128; ++i)
      for (int j = 0; j < 128; ++j) {
        const double* p = t.entry(i, j);
        ASSERT_GE(p[3], 0.0);
        ASSERT_LE(p[3], 1.0);
        for (int c = 0; c < 3; ++c) {
          ASSERT_GE(p[c], 0.0);
          ASSERT_LE(p[c], p[3] * (1 + 1e-15)) << "premultiplied colour above alpha at " << i << "," << j;
        }
      }
  }
}

TEST(PreintegrationTable, LookupIsBilinearBetweenNodesAndExactOnThem) {
  const TransferFunction tf = test::test_transfer_function();
  const int n = 9;
  const PreintegrationTable t(tf, 2.0, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const auto v = t.lookup(double(i) / (n - 1), double(j) / (n - 1));
      for (int c = 0; c < 4; ++c) ASSERT_NEAR(v[c], t.entry(i, j)[c], 1e-15);
    }
  // A quarter of the way in both directions inside cell (3, 5).
  const auto v = t.lookup((3 + 0.25) / (n - 1), (5 + 0.75) / (n - 1));
  for (int c = 0; c < 4; ++c) {
    const double want = 0.75 * (0.25 * t.entry(3, 5)[c] + 0.75 * t.entry(3, 6)[c]) +
                        0.25 * (0.25 * t.entry(4, 5)[c] + 0.75 * t.entry(4, 6)[c]);
    EXPECT_NEAR(v[c], want, 1e-15);
  }
}

TEST(PreintegrationTable, SizeOutsideTheSpecRangeIsAnError) {
  EXPECT_THROW(PreintegrationTable(test::test_transfer_function(), 1.0, 1), Error);
  EXPECT_THROW(PreintegrationTable(test::test_transfer_function(), 1.0, 4097), Error);
}

}  // namespace
}  // namespace bc
