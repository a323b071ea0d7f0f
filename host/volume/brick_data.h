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
  GridBox points;  // which grid points `voxels` holds (of pyramid level `level`'s grid)
  int level = 0;   // contract §13: 0 = the volume itself
  VoxelType type = VoxelType::UInt8;
  std::vector<std::byte> voxels;
};

// Reads the grid points of `brick` plus `ghost` layers each side (contract §5, clipped to the
// grid); at `level` > 0 (contract §13) those of that pyramid level, which `volume` then is.
BrickData load_brick(const VolumeSource& volume, const BrickGrid& grid, const Index3& brick, int ghost = 0,
                     int level = 0);

// Throws bc::Error unless `data` holds exactly the points of brick `brick` with `ghost` layers
// at its level: a renderer given fewer would read outside its buffer, a stale brick a wrong image.
void require_points(const BrickData& data, const BrickGrid& grid, const Index3& brick, int ghost);

}  // namespace bc
