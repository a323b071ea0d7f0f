#pragma once
// The four voxel types of contract §1. Volumes keep their own type in memory and on the GPU.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>

namespace bc {

enum class VoxelType : std::uint8_t { UInt8, UInt16, Int16, Float32 };

constexpr std::size_t voxel_size(VoxelType t) {
  switch (t) {
    case VoxelType::UInt8:
      return 1;
    case VoxelType::UInt16:
    case VoxelType::Int16:
      return 2;
    case VoxelType::Float32:
      return 4;
  }
  return 0;
}

constexpr std::string_view to_string(VoxelType t) {
  switch (t) {
    case VoxelType::UInt8:
      return "uint8";
    case VoxelType::UInt16:
      return "uint16";
    case VoxelType::Int16:
      return "int16";
    case VoxelType::Float32:
      return "float32";
  }
  return "?";
}

constexpr std::optional<VoxelType> parse_voxel_type(std::string_view s) {
  if (s == "uint8") return VoxelType::UInt8;
  if (s == "uint16") return VoxelType::UInt16;
  if (s == "int16") return VoxelType::Int16;
  if (s == "float32") return VoxelType::Float32;
  return std::nullopt;
}

}  // namespace bc
