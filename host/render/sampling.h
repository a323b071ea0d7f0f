#pragma once
// The sampling rule of contract §1, §2 and §4, written once for every C++ renderer (the reference
// in double, the CPU brick caster in float). shaders/sampling.glsl mirrors it for Vulkan; the
// tests hold the three to the contract.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace bc::sampling {

// contract §1: normalised scalar from a voxel value, for a window [lo, hi].
template <typename Real>
inline Real normalise(Real f, Real lo, Real hi) {
  if (hi == lo) return f < lo ? Real(0) : Real(1);
  return std::clamp((f - lo) / (hi - lo), Real(0), Real(1));
}

// contract §1: +Inf and -Inf voxels become hi and lo before interpolation (NaN is kept: it makes
// the sample transparent).
template <typename Real>
inline Real replace_infinity(Real f, Real lo, Real hi) {
  if (f == std::numeric_limits<Real>::infinity()) return hi;
  if (f == -std::numeric_limits<Real>::infinity()) return lo;
  return f;
}

// contract §2: opacity of a sample of thickness dt from the slab opacity a of thickness d_ref,
// alpha = 1 - (1 - a)^(dt/d_ref). The expm1/log1p form stays accurate for tiny exponents and
// gives exactly 1 for a = 1; exponents 1 and 1/2 (step = reference distance, or half of it)
// take exact shortcuts, the latter as a / (1 + sqrt(1 - a)) = 1 - sqrt(1 - a) without its
// cancellation for small a.
template <typename Real>
inline Real corrected_alpha(Real a, Real exponent) {
  if (a <= Real(0)) return Real(0);
  if (a >= Real(1)) return Real(1);
  if (exponent == Real(1)) return a;
  if (exponent == Real(0.5)) return a / (Real(1) + std::sqrt(Real(1) - a));
  return std::clamp(-std::expm1(exponent * std::log1p(-a)), Real(0), Real(1));
}

// contract §4: a grid-unit coordinate on one axis lies in the owned range [lo, hi) of a brick, or
// [lo, hi] when the brick is the last on that axis (hi = dims - 1 then).
template <typename Real>
inline bool owns(Real g, Real lo, Real hi, bool inclusive_hi) {
  return g >= lo && (inclusive_hi ? g <= hi : g < hi);
}

// contract §12: the jitter j(x, y) in [0, 1) of pixel (x, y) of the full image of width W, a
// splitmix64 finaliser of the pixel's index and the seed (64-bit unsigned, modulo 2^64), its top
// 24 bits (exact in float and double). shaders/sampling.glsl's bc_jitter is the same in 32-bit halves.
inline double jitter(std::uint64_t x, std::uint64_t y, std::uint64_t width, std::uint32_t seed) {
  std::uint64_t z = (y * width + x) + (std::uint64_t(seed) << 32) + 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z = z ^ (z >> 31);
  return double(z >> 40) * 0x1p-24;
}

// Range of sample indices k (k >= 1) whose t = (k + j)*dt (j: contract §12's jitter, 0 without)
// may fall in the grid-unit box [lo, hi] for the ray g(t) = o + t*d; one extra index on each
// side, so callers test membership per sample and the rounding of this slab test never drops a
// sample.
struct SampleRange {
  long long first = 1;
  long long last = 0;  // empty when last < first
};

inline SampleRange sample_range(const double o[3], const double d[3], const double lo[3], const double hi[3], double dt,
                                double j) {
  double t0 = 0, t1 = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0) {
      if (o[a] < lo[a] || o[a] > hi[a]) return {1, 0};
      continue;
    }
    double ta = (lo[a] - o[a]) / d[a], tb = (hi[a] - o[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  if (!(t0 <= t1)) return {1, 0};
  // With j = 0 the subtraction is exact: the ends are those of t = k dt, bit for bit.
  const double k0 = std::floor(t0 / dt - j) - 1, k1 = std::ceil(t1 / dt - j) + 1;
  constexpr double kMax = 9.0e18;
  return {static_cast<long long>(std::max(1.0, std::min(k0, kMax))), static_cast<long long>(std::min(k1, kMax))};
}

}  // namespace bc::sampling
