#include "agent/vulkan/cell_texels.h"

#include <algorithm>
#include <cstring>

namespace bc {

namespace {

// Stores the 8 corners of every point's cell as `Packed` texels: Packed(corners) -> bytes.
template <typename T, typename Store>
void pack(const BrickData& brick, std::byte* out, Store store) {
  const GridBox& box = brick.points;
  const std::int64_t nx = box.extent(0), ny = box.extent(1), nz = box.extent(2);
  const T* v = reinterpret_cast<const T*>(brick.voxels.data());
  for (std::int64_t z = 0; z < nz; ++z) {
    const std::int64_t z1 = std::min(z + 1, nz - 1);
    for (std::int64_t y = 0; y < ny; ++y) {
      const std::int64_t y1 = std::min(y + 1, ny - 1);
      const T* r00 = v + nx * (y + ny * z);
      const T* r10 = v + nx * (y1 + ny * z);
      const T* r01 = v + nx * (y + ny * z1);
      const T* r11 = v + nx * (y1 + ny * z1);
      for (std::int64_t x = 0; x < nx; ++x) {
        const std::int64_t x1 = std::min(x + 1, nx - 1);
        const T c[8] = {r00[x], r00[x1], r10[x], r10[x1], r01[x], r01[x1], r11[x], r11[x1]};
        out = store(c, out);
      }
    }
  }
}

}  // namespace

vk::Format cell_texel_format(VoxelType type) {
  switch (type) {
    case VoxelType::UInt8:
      return vk::Format::eR16G16B16A16Uint;
    case VoxelType::UInt16:
    case VoxelType::Int16:
    case VoxelType::Float32:
      break;
  }
  return vk::Format::eR32G32B32A32Uint;
}

std::size_t cell_texel_bytes(VoxelType type) { return 8 * voxel_size(type); }

std::array<std::uint32_t, 3> cell_texel_extent(VoxelType type, const GridBox& points) {
  const auto e = [&](int a) { return static_cast<std::uint32_t>(points.extent(a)); };
  return {type == VoxelType::Float32 ? 2 * e(0) : e(0), e(1), e(2)};
}

void pack_cell_texels(const BrickData& brick, std::span<std::byte> out) {
  std::byte* dst = out.data();
  switch (brick.type) {
    case VoxelType::UInt8:
      pack<std::uint8_t>(brick, dst, [](const std::uint8_t* c, std::byte* o) {
        std::memcpy(o, c, 8);  // little-endian: channel k = c[2k] | c[2k+1] << 8
        return o + 8;
      });
      return;
    case VoxelType::UInt16:
    case VoxelType::Int16:
      pack<std::uint16_t>(brick, dst, [](const std::uint16_t* c, std::byte* o) {
        std::memcpy(o, c, 16);
        return o + 16;
      });
      return;
    case VoxelType::Float32:
      pack<float>(brick, dst, [](const float* c, std::byte* o) {
        std::memcpy(o, c, 32);
        return o + 32;
      });
      return;
  }
}

}  // namespace bc
