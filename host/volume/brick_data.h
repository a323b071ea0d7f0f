#pragma once
// The voxels of one brick, in the volume's own type, as a renderer receives them: exactly the
// grid points of BrickGrid::points (SPEC §5), x fastest.
#include <cstddef>
#include <vector>

#include "host/volume/brick_grid.h"
#include "host/volume/voxel_type.h"

namespace bc {

class VolumeSource;

struct BrickData {
  Index3 brick{0, 0, 0};
  GridBox points;  // which grid points `voxels` holds
  VoxelType type = VoxelType::UInt8;
  std::vector<std::byte> voxels;
};

BrickData load_brick(const VolumeSource& volume, const BrickGrid& grid, const Index3& brick, int ghost = 0);

}  // namespace bc
