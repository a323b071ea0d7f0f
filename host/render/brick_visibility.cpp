#include "host/render/brick_visibility.h"

#include <algorithm>

#include "host/render/grid_ray.h"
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

bool footprint_is_opaque(const FrameSetup& frame, const BrickGrid& grid, const Index3& brick, const TileRect& rect,
                         std::span<const float> alpha) {
  const double tau = frame.render.tau;
  if (tau >= 1 || alpha.size() != std::size_t(rect.pixel_count())) return false;
  const OwnedBox box = owned_box(grid, brick);
  for (int y = 0; y < rect.height; ++y)
    for (int x = 0; x < rect.width; ++x) {
      if (double(alpha[std::size_t(y) * rect.width + x]) >= tau) continue;
      const GridRay ray = to_grid(frame.rays.ray(rect.x + x, rect.y + y), frame.volume);
      const auto run = owned_samples(ray, box, frame.dt);
      if (run.first <= run.last) return false;
    }
  return true;
}

}  // namespace bc
