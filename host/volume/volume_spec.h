#pragma once
// The scene's `volume` key, parsed (scene/scene_parser.cpp) and with paths made absolute.
#include <bit>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include <glm/vec3.hpp>

#include "host/volume/grid_box.h"
#include "host/volume/voxel_type.h"

namespace bc {

struct VolumeSpec {
  enum class Kind { File, Raw, Procedural };
  Kind kind = Kind::Procedural;
  std::filesystem::path path;                // File, Raw
  std::string procedural;                    // Procedural: "shepp-logan" | "marschner-lobb"
  Index3 dims{0, 0, 0};                      // Raw, Procedural
  VoxelType type = VoxelType::UInt8;         // Raw, Procedural
  std::endian endian = std::endian::little;  // Raw
  std::int64_t header_bytes = 0;             // Raw: bytes before the first voxel
  std::optional<glm::dvec3> spacing;         // overrides the file's
  std::optional<glm::dvec3> origin;          // overrides the file's
};

}  // namespace bc
