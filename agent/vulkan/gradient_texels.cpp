#include "agent/vulkan/gradient_texels.h"

#include <cstring>

#include "host/error.h"
#include "host/render/sampling.h"
#include "host/render/shading.h"
#include "host/render/voxel_access.h"

namespace bc {

std::size_t gradient_texel_bytes(const GridBox& points) {
  return static_cast<std::size_t>(points.count()) * 4 * sizeof(float);
}

std::array<std::uint32_t, 3> gradient_texel_extent(const GridBox& points) {
  return {static_cast<std::uint32_t>(points.extent(0)), static_cast<std::uint32_t>(points.extent(1)),
          static_cast<std::uint32_t>(points.extent(2))};
}

void pack_gradient_texels(const FrameSetup& frame, const BrickData& brick, const GridBox& cells,
                          std::span<std::byte> out) {
  if (out.size() < gradient_texel_bytes(brick.points))
    throw Error("pack_gradient_texels: the output holds fewer bytes than the brick's gradients");
  std::memset(out.data(), 0, gradient_texel_bytes(brick.points));
  auto* texels = reinterpret_cast<float*>(out.data());
  const float lo = float(frame.window.lo), hi = float(frame.window.hi);
  const Index3& dims = frame.volume.dims;
  const float h[3] = {float(frame.volume.spacing.x), float(frame.volume.spacing.y), float(frame.volume.spacing.z)};
  dispatch_voxel_type(brick.type, [&](auto tag) {
    using T = decltype(tag);
    const VoxelView<T> view(brick.voxels.data(), brick.points);
    // contract §1: the values after the +-Inf replacement, NaN kept (axis_gradient zeroes it).
    auto value = [&](std::int64_t i, std::int64_t j, std::int64_t k) {
      const float v = float(view.at(i, j, k));
      if constexpr (std::is_same_v<T, float>) return sampling::replace_infinity(v, lo, hi);
      return v;
    };
    for (std::int64_t k = cells.lo[2]; k <= cells.hi[2]; ++k)
      for (std::int64_t j = cells.lo[1]; j <= cells.hi[1]; ++j)
        for (std::int64_t i = cells.lo[0]; i <= cells.hi[0]; ++i) {
          float* g = texels + 4 * ((i - view.lo[0]) + view.nx * (j - view.lo[1]) + view.nxy * (k - view.lo[2]));
          g[0] = shading::axis_gradient<float>([&](std::int64_t q) { return value(q, j, k); }, i, dims[0], h[0]);
          g[1] = shading::axis_gradient<float>([&](std::int64_t q) { return value(i, q, k); }, j, dims[1], h[1]);
          g[2] = shading::axis_gradient<float>([&](std::int64_t q) { return value(i, j, q); }, k, dims[2], h[2]);
        }
  });
}

}  // namespace bc
