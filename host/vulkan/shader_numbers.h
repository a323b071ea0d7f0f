#pragma once
// The host's enums as the numbers the shaders compare (shaders/shader_interface.h): one mapping
// for the brick caster and the compositor. The enums are declared in the shaders' order, so the
// mapping is a cast, pinned here at compile time.
#include <cstdint>

#include "host/scene/scene.h"
#include "host/volume/voxel_type.h"
#include "shaders/shader_interface.h"

namespace bc {

static_assert(int(TileFormat::RGBA32F) == shader::kTileRGBA32F && int(TileFormat::RGBA16F) == shader::kTileRGBA16F &&
              int(TileFormat::RGBA8) == shader::kTileRGBA8);
static_assert(int(VoxelType::UInt8) == shader::kVoxelUInt8 && int(VoxelType::UInt16) == shader::kVoxelUInt16 &&
              int(VoxelType::Int16) == shader::kVoxelInt16 && int(VoxelType::Float32) == shader::kVoxelFloat32);
static_assert(int(Interpolation::Trilinear) == shader::kTrilinear &&
              int(Interpolation::TrilinearHardware) == shader::kTrilinearHardware &&
              int(Interpolation::Nearest) == shader::kNearest);

inline std::int32_t shader_number(TileFormat f) { return static_cast<std::int32_t>(f); }
inline std::int32_t shader_number(VoxelType t) { return static_cast<std::int32_t>(t); }
inline std::int32_t shader_number(Interpolation i) { return static_cast<std::int32_t>(i); }

}  // namespace bc
