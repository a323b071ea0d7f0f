#pragma once
// Float log and exp across 4 SSE2 lanes for the CPU caster's sample loop: the contract §2 opacity
// correction at exponents other than 1 and 1/2, and the specular power of contract §10. Cephes'
// single-precision polynomials (logf: degree 9 on [sqrt(1/2), sqrt(2)); expf: degree 7 on
// |r| <= ln(2)/2 after a Cody-Waite reduction), so each result is within a few float ulps;
// tests/render/simd_math_test.cpp measures the bound against host/render/sampling.h.
#include <emmintrin.h>

namespace bc::simd {

// ln(x) for x in the normal positive floats (no zero, infinity, NaN or denormal handling).
inline __m128 log_ps(__m128 x) {
  const __m128 one = _mm_set1_ps(1.0f);
  const __m128i bits = _mm_castps_si128(x);
  // x = m 2^e with m in [0.5, 1).
  __m128 e = _mm_cvtepi32_ps(_mm_sub_epi32(_mm_srli_epi32(bits, 23), _mm_set1_epi32(126)));
  __m128 m =
      _mm_castsi128_ps(_mm_or_si128(_mm_and_si128(bits, _mm_set1_epi32(0x007fffff)), _mm_set1_epi32(0x3f000000)));
  // m < sqrt(1/2): use 2m - 1 and e - 1, so the argument of the polynomial is in [-0.29, 0.41].
  const __m128 small = _mm_cmplt_ps(m, _mm_set1_ps(0.707106781186547524f));
  e = _mm_sub_ps(e, _mm_and_ps(small, one));
  m = _mm_sub_ps(_mm_add_ps(m, _mm_and_ps(small, m)), one);
  const __m128 z = _mm_mul_ps(m, m);
  __m128 y = _mm_set1_ps(7.0376836292e-2f);
  y = _mm_add_ps(_mm_mul_ps(y, m), _mm_set1_ps(-1.1514610310e-1f));
  y = _mm_add_ps(_mm_mul_ps(y, m), _mm_set1_ps(1.1676998740e-1f));
  y = _mm_add_ps(_mm_mul_ps(y, m), _mm_set1_ps(-1.2420140846e-1f));
  y = _mm_add_ps(_mm_mul_ps(y, m), _mm_set1_ps(1.4249322787e-1f));
  y = _mm_add_ps(_mm_mul_ps(y, m), _mm_set1_ps(-1.6668057665e-1f));
  y = _mm_add_ps(_mm_mul_ps(y, m), _mm_set1_ps(2.0000714765e-1f));
  y = _mm_add_ps(_mm_mul_ps(y, m), _mm_set1_ps(-2.4999993993e-1f));
  y = _mm_add_ps(_mm_mul_ps(y, m), _mm_set1_ps(3.3333331174e-1f));
  y = _mm_mul_ps(_mm_mul_ps(y, m), z);
  y = _mm_add_ps(y, _mm_mul_ps(e, _mm_set1_ps(-2.12194440e-4f)));
  y = _mm_sub_ps(y, _mm_mul_ps(z, _mm_set1_ps(0.5f)));
  return _mm_add_ps(_mm_add_ps(m, y), _mm_mul_ps(e, _mm_set1_ps(0.693359375f)));
}

// y = n ln2 + r with |r| <= ln(2)/2 (Cody-Waite): 2^n and e^r - 1, the polynomial without its
// constant term, so it keeps its relative accuracy for tiny |r|. y <= 0, clamped at -87.
inline void exp_reduce(__m128 y, __m128& two_n, __m128& em1_r) {
  y = _mm_max_ps(y, _mm_set1_ps(-87.0f));
  const __m128i n = _mm_cvtps_epi32(_mm_mul_ps(y, _mm_set1_ps(1.44269504088896341f)));
  const __m128 nf = _mm_cvtepi32_ps(n);
  __m128 r = _mm_sub_ps(y, _mm_mul_ps(nf, _mm_set1_ps(0.693359375f)));
  r = _mm_sub_ps(r, _mm_mul_ps(nf, _mm_set1_ps(-2.12194440e-4f)));
  __m128 p = _mm_set1_ps(1.9875691500e-4f);
  p = _mm_add_ps(_mm_mul_ps(p, r), _mm_set1_ps(1.3981999507e-3f));
  p = _mm_add_ps(_mm_mul_ps(p, r), _mm_set1_ps(8.3334519073e-3f));
  p = _mm_add_ps(_mm_mul_ps(p, r), _mm_set1_ps(4.1665795894e-2f));
  p = _mm_add_ps(_mm_mul_ps(p, r), _mm_set1_ps(1.6666665459e-1f));
  p = _mm_add_ps(_mm_mul_ps(p, r), _mm_set1_ps(5.0000001201e-1f));
  em1_r = _mm_add_ps(r, _mm_mul_ps(_mm_mul_ps(r, r), p));
  two_n = _mm_castsi128_ps(_mm_slli_epi32(_mm_add_epi32(n, _mm_set1_epi32(127)), 23));
}

// e^y - 1 for y <= 0 (below -87 it is -1 in float), accurate relative to the result also for
// tiny |y|: 2^n (e^r - 1) + (2^n - 1).
inline __m128 expm1_nonpositive_ps(__m128 y) {
  __m128 two_n, em1_r;
  exp_reduce(y, two_n, em1_r);
  return _mm_add_ps(_mm_mul_ps(two_n, em1_r), _mm_sub_ps(two_n, _mm_set1_ps(1.0f)));
}

// e^y for y <= 0, relative accuracy down to e^-87.
inline __m128 exp_nonpositive_ps(__m128 y) {
  __m128 two_n, em1_r;
  exp_reduce(y, two_n, em1_r);
  return _mm_mul_ps(two_n, _mm_add_ps(em1_r, _mm_set1_ps(1.0f)));
}

// contract §2 opacity correction alpha = 1 - (1 - a)^e = -expm1(e ln(1 - a)), 0 for a <= 0 and 1
// for a >= 1. ln(1 - a) carries the rounding error of 1 - a (recovered exactly, Fast2Sum) as
// a first-order term, so small opacities keep their relative accuracy.
inline __m128 corrected_alpha_ps(__m128 a, __m128 exponent) {
  const __m128 zero = _mm_setzero_ps(), one = _mm_set1_ps(1.0f);
  const __m128 positive = _mm_cmpgt_ps(a, zero), opaque = _mm_cmpge_ps(a, one);
  const __m128 safe = _mm_min_ps(_mm_max_ps(a, zero), _mm_set1_ps(0.99999994f));  // 1 - 2^-24
  const __m128 u = _mm_sub_ps(one, safe);
  const __m128 lost = _mm_sub_ps(_mm_sub_ps(one, u), safe);  // (1 - u) - a, exact: 1 - a = u + lost
  const __m128 ln = _mm_add_ps(log_ps(u), _mm_div_ps(lost, u));
  const __m128 alpha = _mm_sub_ps(zero, expm1_nonpositive_ps(_mm_min_ps(_mm_mul_ps(exponent, ln), zero)));
  return _mm_or_ps(_mm_and_ps(opaque, one),
                   _mm_andnot_ps(opaque, _mm_and_ps(positive, _mm_min_ps(_mm_max_ps(alpha, zero), one))));
}

// x^p for x in [0, 1] and p >= 1 (contract §10's specular power): 0 at x = 0.
inline __m128 pow_unit_ps(__m128 x, __m128 p) {
  const __m128 positive = _mm_cmpgt_ps(x, _mm_setzero_ps());
  const __m128 safe = _mm_max_ps(x, _mm_set1_ps(1e-30f));
  const __m128 y = _mm_min_ps(_mm_mul_ps(p, log_ps(safe)), _mm_setzero_ps());
  return _mm_and_ps(positive, exp_nonpositive_ps(y));
}

// x^p for an integer p >= 1 by binary powering (p up to 1e4: at most 14 squarings): a few
// multiplies where log and exp cost dozens; relative error about p ulps, as the log form's.
inline __m128 pow_int_ps(__m128 x, unsigned p) {
  __m128 result = _mm_set1_ps(1.0f);
  for (; p; p >>= 1) {
    if (p & 1) result = _mm_mul_ps(result, x);
    if (p > 1) x = _mm_mul_ps(x, x);
  }
  return result;
}

// 1/sqrt(x) for normal positive x: the 12-bit estimate and one Newton step (about 2 ulps).
inline __m128 rsqrt_ps(__m128 x) {
  const __m128 r = _mm_rsqrt_ps(x);
  return _mm_mul_ps(_mm_mul_ps(_mm_set1_ps(0.5f), r), _mm_sub_ps(_mm_set1_ps(3.0f), _mm_mul_ps(_mm_mul_ps(x, r), r)));
}

}  // namespace bc::simd
