#include "host/render/brick_visibility.h"

#include <algorithm>

#include "host/render/sampling.h"

namespace bc {

bool brick_is_empty(const BrickValueRange& r, const FrameSetup& frame) {
  const double lo = frame.window.lo, hi = frame.window.hi;
  const bool finite = r.lo <= r.hi;
  if (!finite && !r.pos_inf && !r.neg_inf) return true;  // only NaN: every sample is transparent
  double s0 = 1, s1 = 0;
  if (finite) {
    s0 = sampling::normalise(r.lo, lo, hi);
    s1 = sampling::normalise(r.hi, lo, hi);
  }
  if (r.neg_inf) s0 = std::min(s0, sampling::normalise(lo, lo, hi)), s1 = std::max(s1, sampling::normalise(lo, lo, hi));
  if (r.pos_inf) s0 = std::min(s0, sampling::normalise(hi, lo, hi)), s1 = std::max(s1, sampling::normalise(hi, lo, hi));
  return frame.transfer_function.max_alpha(s0, s1) <= 0;
}

bool footprint_is_opaque(std::span<const float> alpha, double tau) {
  if (tau >= 1 || alpha.empty()) return false;
  return std::all_of(alpha.begin(), alpha.end(), [&](float a) { return double(a) >= tau; });
}

}  // namespace bc
