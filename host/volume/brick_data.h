#pragma once
// The voxels of one brick, in the volume's own type, as a renderer receives them: exactly the
// grid points of BrickGrid::points (contract §5), x fastest.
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

// Reads the grid points of `brick` plus `ghost` layers each side (contract §5, clipped to the grid).
BrickData load_brick(const VolumeSource& volume, const BrickGrid& grid, const Index3& brick, int ghost = 0);

// Throws bc::Error unless `data` holds exactly the points of brick `brick` with `ghost` layers:
// a renderer given fewer would read outside its buffer, one given a stale brick a wrong image.
void require_points(const BrickData& data, const BrickGrid& grid, const Index3& brick, int ghost);

}  // namespace bc
