#include "host/volume/brick_data.h"

#include <string>

#include "host/error.h"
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

namespace {
std::string box_text(const GridBox& b) {
  std::string s;
  for (int a = 0; a < 3; ++a) s += (a ? " x [" : "[") + std::to_string(b.lo[a]) + ", " + std::to_string(b.hi[a]) + ")";
  return s;
}
}  // namespace

void require_points(const BrickData& data, const BrickGrid& grid, const Index3& brick, int ghost) {
  const GridBox want = grid.points(brick, ghost);
  if (data.points == want && data.voxels.size() == std::size_t(want.count()) * voxel_size(data.type)) return;
  throw Error("brick (" + std::to_string(brick[0]) + ", " + std::to_string(brick[1]) + ", " + std::to_string(brick[2]) +
              "): holds grid points " + box_text(data.points) + " but this frame reads " + box_text(want) + " (" +
              std::to_string(ghost) + " ghost layers, contract §5)");
}

}  // namespace bc
