// The CPU caster's vectorised log/exp (agent/cpu/simd_math.h) against host/render/sampling.h's
// corrected_alpha in double: the stated error bound of the fast opacity correction path.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "agent/cpu/opacity_table.h"
#include "agent/cpu/simd_math.h"
#include "host/render/sampling.h"

namespace bc {
namespace {

// Opacities spread over [0, 1] with the extremes: tiny, near 1, exactly 0 and 1, out of range.
std::vector<float> opacities() {
  std::vector<float> a{-0.5f, 0.0f, 1e-30f, 1e-9f, 1e-7f, 1e-5f, 1e-3f, 0.999f, 0.9999999f, 0.99999994f, 1.0f, 1.5f};
  for (int i = 0; i <= 100000; ++i) a.push_back(float(i) / 100000);
  return a;
}

TEST(SimdMath, CorrectedAlphaIsWithinItsBoundOfTheDoubleRule) {
  const auto a = opacities();
  double worst_abs = 0, worst_rel = 0;
  for (const double e : {0.01, 0.25, 0.3, 0.75, 1.5, 2.0, 4.0, 100.0}) {
    for (std::size_t i = 0; i < a.size(); i += 4) {
      alignas(16) float in[4], out[4];
      for (int l = 0; l < 4; ++l) in[l] = a[std::min(i + l, a.size() - 1)];
      _mm_store_ps(out, simd::corrected_alpha_ps(_mm_load_ps(in), _mm_set1_ps(float(e))));
      for (int l = 0; l < 4; ++l) {
        const double want = sampling::corrected_alpha<double>(in[l], double(float(e)));
        ASSERT_FALSE(std::isnan(out[l]));
        ASSERT_GE(out[l], 0.0f);
        ASSERT_LE(out[l], 1.0f);
        const double err = std::abs(double(out[l]) - want);
        worst_abs = std::max(worst_abs, err);
        if (want > 0) worst_rel = std::max(worst_rel, err / want);
        if (in[l] <= 0) {
          ASSERT_EQ(out[l], 0.0f);
        }
        if (in[l] >= 1) {
          ASSERT_EQ(out[l], 1.0f);
        }
      }
    }
  }
  std::printf("fast corrected alpha: max abs error %.3g, max relative error %.3g\n", worst_abs, worst_rel);
  // A few float ulps relative, so a ray of hundreds of samples stays inside the 1e-5 of
  // bricked == reference (the composite's error is at most the sum of the samples').
  // Measured 1.9e-7 relative, 7.6e-8 absolute.
  EXPECT_LE(worst_rel, 4e-7);
  EXPECT_LE(worst_abs, 1.5e-7);
}

TEST(SimdMath, SpecularPowerIsWithinItsBound) {
  double worst = 0;
  for (const float p : {1.0f, 2.0f, 32.0f, 1000.0f, 1e4f}) {
    for (int i = 0; i <= 100000; i += 4) {
      alignas(16) float in[4], out[4];
      for (int l = 0; l < 4; ++l) in[l] = float(std::min(i + l, 100000)) / 100000;
      _mm_store_ps(out, simd::pow_unit_ps(_mm_load_ps(in), _mm_set1_ps(p)));
      for (int l = 0; l < 4; ++l) {
        if (in[l] == 0) {
          ASSERT_EQ(out[l], 0.0f);
          continue;
        }
        const double want = std::pow(double(in[l]), double(p));
        const double err = std::abs(double(out[l]) - want);
        // Relative to the result: log's ulps of |ln x|, times p, plus exp's ulps.
        const double allowed = (3e-7 + 2.4e-7 * p * std::abs(std::log(double(in[l])))) * want + 1e-30;
        if (want > 1e-30) worst = std::max(worst, err / (want * (1 + p * std::abs(std::log(double(in[l]))))));
        ASSERT_LE(err, allowed) << "x " << in[l] << " p " << p;
      }
    }
  }
  std::printf("fast x^p: max relative error %.3g per unit of (1 + p |ln x|)\n", worst);
  EXPECT_EQ(_mm_cvtss_f32(simd::pow_unit_ps(_mm_setzero_ps(), _mm_set1_ps(32))), 0.0f);
}

}  // namespace
}  // namespace bc

namespace bc {
namespace {

TEST(OpacityTable, IsWithinItsStatedBoundOrNotBuilt) {
  for (const double e : {0.05, 0.25, 0.3, 0.75, 1.5, 2.0, 4.0}) {
    const auto table = OpacityTable::build(e);
    ASSERT_TRUE(table) << "exponent " << e << " should be tabulated";
    EXPECT_LE(table->bound(), OpacityTable::kMaxError);
    double worst = 0;
    for (int i = -10; i <= 200010; i += 4) {
      alignas(16) float in[4], out[4];
      for (int l = 0; l < 4; ++l) in[l] = float(i + l) / 200000;
      _mm_store_ps(out, (*table)(_mm_load_ps(in)));
      for (int l = 0; l < 4; ++l) {
        const double want = sampling::corrected_alpha<double>(in[l], double(float(e)));
        worst = std::max(worst, std::abs(double(out[l]) - want));
        if (in[l] <= 0) {
          ASSERT_EQ(out[l], 0.0f);
        }
        if (in[l] >= 1) {
          ASSERT_EQ(out[l], 1.0f);
        }
      }
    }
    std::printf("opacity table, exponent %g: bound %.3g, max error %.3g\n", e, table->bound(), worst);
    // The interpolation bound plus the float rounding of the entries and the lerp.
    EXPECT_LE(worst, table->bound() + 9e-8);  // measured <= 7.1e-8 in all
  }
  EXPECT_FALSE(OpacityTable::build(100.0)) << "F is too curved at e = 100: the log/exp path takes it";
}

}  // namespace
}  // namespace bc
