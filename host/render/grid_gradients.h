#pragma once
// contract §10 gradients of grid points in float, one rule for both casters (the CPU caster's
// per-frame buffer and the Vulkan caster's gradient texels): 4 floats a point (gx, gy, gz, and
// one left as it is), at the point's local index in the brick's points box, from the values
// after contract §1's +-Inf replacement (axis_gradient zeroes a difference with a NaN).
#include <cstdint>
#include <type_traits>

#include "host/render/frame_setup.h"
#include "host/render/sampling.h"
#include "host/render/shading.h"
#include "host/render/voxel_access.h"

namespace bc {

// A voxel as float with contract §1's +-Inf replacement (NaN kept).
template <typename T>
inline float voxel_value(const VoxelView<T>& view, std::int64_t i, std::int64_t j, std::int64_t k, float lo, float hi) {
  const float v = float(view.at(i, j, k));
  if constexpr (std::is_same_v<T, float>) return sampling::replace_infinity(v, lo, hi);
  return v;
}

// The gradients of the corners of `cells` (the points its samples interpolate) on the planes
// z in [k0, k1), written into `out`, which spans view's whole box; other points are not touched.
template <typename T>
void grid_point_gradients(const FrameSetup& f, const VoxelView<T>& view, const GridBox& cells, std::int64_t k0,
                          std::int64_t k1, float* out) {
  const float lo = float(f.window.lo), hi = float(f.window.hi);
  const Index3& dims = f.volume.dims;
  const float h[3] = {float(f.volume.spacing.x), float(f.volume.spacing.y), float(f.volume.spacing.z)};
  for (std::int64_t k = k0; k < k1; ++k)
    for (std::int64_t j = cells.lo[1]; j <= cells.hi[1]; ++j)
      for (std::int64_t i = cells.lo[0]; i <= cells.hi[0]; ++i) {
        float* g = out + 4 * ((i - view.lo[0]) + view.nx * (j - view.lo[1]) + view.nxy * (k - view.lo[2]));
        g[0] = shading::axis_gradient<float>([&](std::int64_t q) { return voxel_value(view, q, j, k, lo, hi); }, i,
                                             dims[0], h[0]);
        g[1] = shading::axis_gradient<float>([&](std::int64_t q) { return voxel_value(view, i, q, k, lo, hi); }, j,
                                             dims[1], h[1]);
        g[2] = shading::axis_gradient<float>([&](std::int64_t q) { return voxel_value(view, i, j, q, lo, hi); }, k,
                                             dims[2], h[2]);
      }
}

}  // namespace bc
