#pragma once
// Reading a voxel of a brick (or whole-volume) buffer in its own type, and the two
// interpolations of contract §1. Shared by the reference renderer (double) and the CPU brick
// caster (float).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "host/volume/grid_box.h"
#include "host/volume/voxel_type.h"

namespace bc {

// A typed view over the voxels of a box of grid points, x fastest.
template <typename T>
struct VoxelView {
  const T* data = nullptr;
  Index3 lo{0, 0, 0};  // grid index of data[0]
  std::int64_t nx = 0, nxy = 0;

  VoxelView(const std::byte* bytes, const GridBox& box)
      : data(reinterpret_cast<const T*>(bytes)), lo(box.lo), nx(box.extent(0)), nxy(box.extent(0) * box.extent(1)) {}

  // Value at global grid index (i, j, k), which must lie in the box.
  T at(std::int64_t i, std::int64_t j, std::int64_t k) const {
    return data[(i - lo[0]) + nx * (j - lo[1]) + nxy * (k - lo[2])];
  }
};

template <VoxelType V>
struct VoxelCType;
template <>
struct VoxelCType<VoxelType::UInt8> {
  using type = std::uint8_t;
};
template <>
struct VoxelCType<VoxelType::UInt16> {
  using type = std::uint16_t;
};
template <>
struct VoxelCType<VoxelType::Int16> {
  using type = std::int16_t;
};
template <>
struct VoxelCType<VoxelType::Float32> {
  using type = float;
};

// Calls f(std::integral_constant-like tag) with the C type of a runtime voxel type.
template <typename F>
decltype(auto) dispatch_voxel_type(VoxelType t, F&& f) {
  switch (t) {
    case VoxelType::UInt8:
      return f(std::uint8_t{});
    case VoxelType::UInt16:
      return f(std::uint16_t{});
    case VoxelType::Int16:
      return f(std::int16_t{});
    case VoxelType::Float32:
      break;
  }
  return f(float{});
}

}  // namespace bc
