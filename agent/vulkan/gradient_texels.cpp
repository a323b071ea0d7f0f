#include "agent/vulkan/gradient_texels.h"

#include <cstring>

#include "host/error.h"
#include "host/render/grid_gradients.h"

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
  dispatch_voxel_type(brick.type, [&](auto tag) {
    const VoxelView<decltype(tag)> view(brick.voxels.data(), brick.points);
    grid_point_gradients(frame, view, cells, cells.lo[2], cells.hi[2] + 1, texels);
  });
}

}  // namespace bc
