#pragma once
// The GPU layout of a brick's voxels for exact interpolation (shaders/render_brick.comp): one
// texel per grid point holding the 8 corners of the cell that starts there, in the volume's
// own type, so a trilinear sample is one texel fetch. Corners past the box repeat its edge.
//   uint8:  RGBA16_UINT, channel c = corner 2c | corner 2c+1 << 8
//   uint16, int16: RGBA32_UINT, channel c = corner 2c | corner 2c+1 << 16 (int16 as its bits)
//   float32: two RGBA32_UINT texels of the bits, x = 2i: corners 0..3, x = 2i + 1: corners 4..7
// Corner k is at offset (k & 1, k >> 1 & 1, k >> 2) from the texel's grid point.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include <vulkan/vulkan.hpp>

#include "host/volume/brick_data.h"

namespace bc {

vk::Format cell_texel_format(VoxelType type);
std::size_t cell_texel_bytes(VoxelType type);  // per grid point
std::array<std::uint32_t, 3> cell_texel_extent(VoxelType type, const GridBox& points);

// Writes the texels of `brick` into `out` (cell_texel_bytes * points, x fastest).
void pack_cell_texels(const BrickData& brick, std::span<std::byte> out);

}  // namespace bc
