#include "host/volume/brick_data.h"

#include "host/volume/volume_source.h"

namespace bc {

BrickData load_brick(const VolumeSource& volume, const BrickGrid& grid, const Index3& brick, int ghost) {
  BrickData data;
  data.brick = brick;
  data.points = grid.points(brick, ghost);
  data.type = volume.info().type;
  data.voxels.resize(static_cast<std::size_t>(data.points.count()) * voxel_size(data.type));
  volume.read(data.points, data.voxels);
  return data;
}

}  // namespace bc
