// The sampling rule of contract §1, §2 and §4 in GLSL: mirrors host/render/sampling.h and
// host/render/grid_ray.h. Double where the C++ uses double (sample membership), float where the
// CPU caster uses float. `precise` keeps every operation unfused, as -ffp-contract=off does on
// the host, so both sides round identically.
#include "shader_interface.h"

// contract §1: normalised scalar for a window [lo, hi].
float bc_normalise(float f, float lo, float hi) {
  if (hi == lo) return f < lo ? 0.0 : 1.0;
  precise float s = (f - lo) / (hi - lo);
  return clamp(s, 0.0, 1.0);
}

// contract §1: +Inf and -Inf voxels become hi and lo before interpolation; NaN is kept.
float bc_replace_infinity(float f, float lo, float hi) {
  if (isinf(f)) return f > 0.0 ? hi : lo;
  return f;
}

// log(1 + x) for x in (-1, 0], accurate to a few ulp (GLSL has no log1p, and log() near 1 has
// only absolute accuracy). fdlibm's scheme: u = 1 + x = m 2^e with m in [sqrt(1/2), sqrt(2)),
// log(m) = 2 atanh(f / (2 + f)) with f = m - 1 exact, plus the rounding error of u.
float bc_log1p(float x) {
  precise float u = 1.0 + x;
  if (u == 1.0) return x;
  int e;
  float m = frexp(u, e);
  if (m < 0.70710678) {
    m *= 2.0;
    e -= 1;
  }
  precise float c = (x - (u - 1.0)) / u;
  precise float f = m - 1.0;
  precise float s = f / (2.0 + f);
  precise float z = s * s;
  precise float r = z * (2.0 / 3.0 + z * (2.0 / 5.0 + z * (2.0 / 7.0 + z * (2.0 / 9.0 + z * (2.0 / 11.0)))));
  precise float log_m = 2.0 * s + s * r;
  const float ln2_hi = 6.9313812256e-01;  // fdlibm's split of ln 2: e * ln2_hi is exact
  const float ln2_lo = 9.0580006145e-06;
  precise float result = float(e) * ln2_hi + ((log_m + c) + float(e) * ln2_lo);
  return result;
}

// exp(y) - 1 for y <= 0: Taylor series near 0 (where exp(y) - 1 cancels), exp() beyond.
float bc_expm1(float y) {
  if (y > -0.35) {
    precise float p =
        y * (1.0 + y * (1.0 / 2.0 + y * (1.0 / 6.0 + y * (1.0 / 24.0 + y * (1.0 / 120.0 + y * (1.0 / 720.0 +
        y * (1.0 / 5040.0 + y * (1.0 / 40320.0 + y * (1.0 / 362880.0)))))))));
    return p;
  }
  precise float q = exp(y) - 1.0;
  return q;
}

// contract §2: opacity of a sample of thickness dt, alpha = 1 - (1 - a)^(dt / d_ref), with the
// shortcuts of sampling::corrected_alpha. `mode` says which one the exponent takes
// (kAlphaExponentOne, kAlphaExponentHalf or kAlphaExponentAny); a compile-time constant in the
// caster, so only one path is built.
float bc_corrected_alpha(float a, float exponent, int mode) {
  float alpha;
  if (mode == kAlphaExponentOne) {
    alpha = a;
  } else if (mode == kAlphaExponentHalf) {
    precise float h = 1.0 - sqrt(1.0 - clamp(a, 0.0, 1.0));
    alpha = h;
  } else {
    precise float y = exponent * bc_log1p(-clamp(a, 0.0, 0.99999994));
    alpha = clamp(-bc_expm1(y), 0.0, 1.0);
  }
  return a <= 0.0 ? 0.0 : a >= 1.0 ? 1.0 : alpha;
}

// contract §4: g in [lo, hi), or [lo, hi] on the last brick of an axis.
bool bc_owns(double g, double lo, double hi, bool inclusive_hi) {
  return g >= lo && (inclusive_hi ? g <= hi : g < hi);
}

// 64-bit unsigned arithmetic modulo 2^64 in two 32-bit halves (x low, y high), so the jitter
// needs no shaderInt64.
uvec2 bc_add64(uvec2 a, uvec2 b) {
  uint carry;
  const uint lo = uaddCarry(a.x, b.x, carry);
  return uvec2(lo, a.y + b.y + carry);
}
uvec2 bc_mul64(uvec2 a, uvec2 b) {
  uint hi, lo;
  umulExtended(a.x, b.x, hi, lo);
  return uvec2(lo, hi + a.x * b.y + a.y * b.x);
}
uvec2 bc_xor_shift64(uvec2 a, int n) {  // a ^ (a >> n), 0 < n < 32
  return a ^ uvec2((a.x >> n) | (a.y << (32 - n)), a.y >> n);
}

// sampling::jitter (contract §12): j(x, y) in [0, 1) of pixel (x, y) of the full image of width W.
double bc_jitter(uint x, uint y, uint width, uint seed) {
  uint hi, lo;
  umulExtended(y, width, hi, lo);
  uvec2 z = bc_add64(uvec2(lo, hi), uvec2(x, 0u));
  z = bc_add64(z, uvec2(0u, seed));
  z = bc_add64(z, uvec2(0x7F4A7C15u, 0x9E3779B9u));
  z = bc_mul64(bc_xor_shift64(z, 30), uvec2(0x1CE4E5B9u, 0xBF58476Du));
  z = bc_mul64(bc_xor_shift64(z, 27), uvec2(0x133111EBu, 0x94D049BBu));
  z = bc_xor_shift64(z, 31);
  return double(z.y >> 8u) * (1.0lf / 16777216.0lf);
}

// grid_position of grid_ray.h: g_k = o + ((k + j) dt) d on one axis, unfused (contract §4, §12).
double bc_grid_position(double o, double d, double k, double j, double dt) {
  precise double t = (k + j) * dt;
  precise double g = o + t * d;
  return g;
}

// sampling::sample_range: a superset [first, last] of the k >= 1 whose t = (k + j) dt may fall
// in [lo, hi]; empty when last < first. k is held in double (exact integers).
void bc_sample_range(dvec3 o, dvec3 d, dvec3 lo, dvec3 hi, double dt, double j, out double first, out double last) {
  double t0 = 0.0lf, t1 = 1.0e308lf;  // at least one axis of d is non-zero: t1 ends finite
  first = 1.0lf;
  last = 0.0lf;
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0.0lf) {
      if (o[a] < lo[a] || o[a] > hi[a]) return;
      continue;
    }
    precise double ta = (lo[a] - o[a]) / d[a];
    precise double tb = (hi[a] - o[a]) / d[a];
    t0 = max(t0, min(ta, tb));
    t1 = min(t1, max(ta, tb));
  }
  if (!(t0 <= t1)) return;
  precise double k0 = floor(t0 / dt - j) - 1.0lf;
  precise double k1 = ceil(t1 / dt - j) + 1.0lf;
  const double k_max = 9.0e18lf;
  first = max(1.0lf, min(k0, k_max));
  last = min(k1, k_max);
}
