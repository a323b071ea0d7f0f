#include "host/volume/brick_data.h"

#include <string>

#include "host/error.h"
#include "host/volume/volume_source.h"

namespace bc {

BrickData load_brick(const VolumeSource& volume, const BrickGrid& grid, const Index3& brick, int ghost, int level) {
  if (volume.info().dims != level_dims(grid.dims(), level))
    throw Error("load_brick: the volume given is not pyramid level " + std::to_string(level) + " of the grid");
  BrickData data;
  data.brick = brick;
  data.level = level;
  data.points = grid.points(brick, ghost, level);
  data.type = volume.info().type;
  data.voxels.resize(static_cast<std::size_t>(data.points.count()) * voxel_size(data.type));
  volume.read(data.points, data.voxels);
  return data;
}

namespace {
std::string box_text(const GridBox& b) {
  std::string s;
  for (int a = 0; a < 3; ++a) s += (a ? " x [" : "[") + std::to_string(b.lo[a]) + ", " + std::to_string(b.hi[a]) + ")";
  return s;
}
}  // namespace

void require_points(const BrickData& data, const BrickGrid& grid, const Index3& brick, int ghost) {
  const GridBox want = grid.points(brick, ghost, data.level);
  if (data.points == want && data.voxels.size() == std::size_t(want.count()) * voxel_size(data.type)) return;
  throw Error("brick (" + std::to_string(brick[0]) + ", " + std::to_string(brick[1]) + ", " + std::to_string(brick[2]) +
              "): holds grid points " + box_text(data.points) + " but this frame reads " + box_text(want) + " (" +
              std::to_string(ghost) + " ghost layers, level " + std::to_string(data.level) + ", contract §5, §13)");
}

}  // namespace bc
