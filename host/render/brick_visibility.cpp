#include "host/render/brick_visibility.h"

#include <algorithm>
#include <cmath>

#include "host/render/grid_ray.h"
#include "host/render/sampling.h"

namespace bc {

namespace {
// `into` widened to hold `r` too.
void merge(BrickValueRange& into, const BrickValueRange& r) {
  if (r.lo <= r.hi) {
    const bool had_finite = into.lo <= into.hi;
    into.lo = had_finite ? std::min(into.lo, r.lo) : r.lo;
    into.hi = had_finite ? std::max(into.hi, r.hi) : r.hi;
  }
  into.pos_inf = into.pos_inf || r.pos_inf;
  into.neg_inf = into.neg_inf || r.neg_inf;
}
}  // namespace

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
  if (frame.render.preintegrated) {
    // contract §7.1: the §11 lookup blends the table nodes on either side of each scalar, and
    // entry (i, j) holds the opacity between nodes i and j; so the interval widens to the nodes
    // around it. The casters take s (N - 1) in float: a node within rounding of it counts too.
    constexpr double kRounding = 1e-6;
    const double last = double(frame.render.preintegration_table - 1);
    s0 = std::max(0.0, std::floor((s0 - kRounding) * last) / last);
    s1 = std::min(1.0, std::ceil((s1 + kRounding) * last) / last);
  }
  return frame.transfer_function.max_alpha(s0, s1) <= 0;
}

bool brick_is_empty(std::span<const BrickValueRange> ranges, const BrickGrid& grid, const Index3& brick,
                    const FrameSetup& frame) {
  const BrickValueRange& own = ranges[std::size_t(grid.id(brick))];
  if (!frame.render.preintegrated) return brick_is_empty(own, frame);
  // Segments run between scalars of p_{k-1} and p_k: their union over the reach holds them all.
  const std::int64_t layers = static_cast<std::int64_t>(std::ceil(frame.render.step));
  const std::int64_t reach = (layers + grid.brick_size() - 1) / grid.brick_size();
  BrickValueRange merged = own;
  Index3 n;
  for (n[2] = std::max<std::int64_t>(0, brick[2] - reach); n[2] <= std::min(grid.counts()[2] - 1, brick[2] + reach);
       ++n[2])
    for (n[1] = std::max<std::int64_t>(0, brick[1] - reach); n[1] <= std::min(grid.counts()[1] - 1, brick[1] + reach);
         ++n[1])
      for (n[0] = std::max<std::int64_t>(0, brick[0] - reach); n[0] <= std::min(grid.counts()[0] - 1, brick[0] + reach);
           ++n[0]) {
        merge(merged, ranges[std::size_t(grid.id(n))]);
      }
  return brick_is_empty(merged, frame);
}

bool footprint_is_opaque(const FrameSetup& frame, const BrickGrid& grid, const Index3& brick, const TileRect& rect,
                         std::span<const float> alpha) {
  const double tau = frame.render.tau;
  if (tau >= 1 || alpha.size() != std::size_t(rect.pixel_count())) return false;
  const OwnedBox box = owned_box(grid, brick);
  for (int y = 0; y < rect.height; ++y)
    for (int x = 0; x < rect.width; ++x) {
      if (double(alpha[std::size_t(y) * rect.width + x]) >= tau) continue;
      const GridRay ray = frame.grid_ray(rect.x + x, rect.y + y);
      const auto run = owned_samples(ray, box, frame.dt);
      if (run.first <= run.last) return false;
    }
  return true;
}

}  // namespace bc
