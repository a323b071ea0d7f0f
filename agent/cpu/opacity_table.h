#pragma once
// The CPU caster's per-frame table of contract §2's corrected opacity F(a) = 1 - (1 - a)^e for
// exponents other than 1 and 1/2: linear interpolation in a over [0, kTop], where F is
// smooth, so a sample costs two loads instead of a log and an exp. Built only when its
// interpolation error bound (h^2/8 max |F''|, in double) is below kMaxError; opacities above
// kTop and frames whose exponent makes F too curved (e above ~10) take simd_math.h instead.
#include <cmath>
#include <cstdint>
#include <optional>
#include <vector>

#include <emmintrin.h>

#include "agent/cpu/simd_math.h"
#include "host/render/sampling.h"

namespace bc {

class OpacityTable {
 public:
  // Bins of width 2^-14 in a, so a's scaling to a bin position is exact (a float error there
  // would shift the lookup by F' times it); the table stops at kTop = 15/16.
  static constexpr int kScale = 16384;
  static constexpr float kTop = 0.9375f;
  static constexpr int kBins = 15360;        // kTop * kScale
  static constexpr double kMaxError = 5e-8;  // below the float path's own (simd_math_test)

  // The table for exponent e, or nothing when its bound exceeds kMaxError.
  static std::optional<OpacityTable> build(double exponent) {
    const double h = 1.0 / kScale;
    // |F''(a)| = e |e - 1| (1 - a)^(e - 2) is monotone in a: its maximum is at an end.
    auto curvature = [&](double a) { return exponent * std::abs(exponent - 1) * std::pow(1 - a, exponent - 2); };
    const double bound = h * h / 8 * std::max(curvature(0), curvature(kTop));
    if (!(bound <= kMaxError)) return std::nullopt;
    OpacityTable t;
    t.bound_ = bound;
    t.exponent_ = float(exponent);
    t.values_.resize(kBins + 2);
    for (int i = 0; i <= kBins; ++i) t.values_[i] = float(sampling::corrected_alpha<double>(i * h, exponent));
    t.values_[kBins + 1] = t.values_[kBins];  // a = kTop exactly reads bin kBins
    return t;
  }

  double bound() const { return bound_; }

  // Corrected opacity of 4 lanes (a <= 0: 0, a >= 1: 1).
  __m128 operator()(__m128 a) const {
    const __m128 zero = _mm_setzero_ps();
    const __m128 x = _mm_mul_ps(_mm_min_ps(_mm_max_ps(a, zero), _mm_set1_ps(kTop)), _mm_set1_ps(float(kScale)));
    const __m128i i = _mm_cvttps_epi32(x);
    const __m128 w = _mm_sub_ps(x, _mm_cvtepi32_ps(i));
    alignas(16) std::int32_t idx[4];
    _mm_store_si128(reinterpret_cast<__m128i*>(idx), i);
    const float* v = values_.data();
    const __m128 v0 = _mm_setr_ps(v[idx[0]], v[idx[1]], v[idx[2]], v[idx[3]]);
    const __m128 v1 = _mm_setr_ps(v[idx[0] + 1], v[idx[1] + 1], v[idx[2] + 1], v[idx[3] + 1]);
    __m128 alpha = _mm_add_ps(v0, _mm_mul_ps(w, _mm_sub_ps(v1, v0)));
    const __m128 high = _mm_cmpgt_ps(a, _mm_set1_ps(kTop));
    if (_mm_movemask_ps(high))
      alpha =
          _mm_or_ps(_mm_andnot_ps(high, alpha), _mm_and_ps(high, simd::corrected_alpha_ps(a, _mm_set1_ps(exponent_))));
    return alpha;
  }

 private:
  OpacityTable() = default;
  double bound_ = 0;
  float exponent_ = 1;
  std::vector<float> values_;
};

}  // namespace bc
