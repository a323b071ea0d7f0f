#pragma once
// What every part of brickcast knows of a volume without reading its voxels (contract §1).
#include <array>
#include <cstdint>

#include <glm/vec3.hpp>

#include "host/volume/grid_box.h"
#include "host/volume/voxel_type.h"

namespace bc {

struct VolumeInfo {
  Index3 dims{0, 0, 0};               // grid points per axis, each >= 2
  glm::dvec3 spacing{1.0, 1.0, 1.0};  // world units between grid points
  glm::dvec3 origin{0.0, 0.0, 0.0};   // world position of grid point (0,0,0)
  VoxelType type = VoxelType::UInt8;

  std::int64_t point_count() const { return dims[0] * dims[1] * dims[2]; }
  GridBox whole() const { return GridBox{{0, 0, 0}, dims}; }
};

// The default window of contract §1: min and max of the volume's finite values (or, for a
// procedural source, the stored range of f in [0, 1]).
struct ValueRange {
  double lo = 0.0;
  double hi = 1.0;
};

}  // namespace bc
