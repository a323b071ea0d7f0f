#pragma once
// The voxels of one brick, in the volume's own type, as a renderer receives them: exactly the
// grid points of BrickGrid::points (contract §5), x fastest.
#include <cstddef>
#include <memory>
#include <mutex>
#include <vector>

#include "host/volume/brick_grid.h"
#include "host/volume/voxel_type.h"

namespace bc {

class VolumeSource;
struct MacrocellRanges;  // host/render/macrocells.h

// What a renderer derives from a brick's voxels once and keeps with the brick (contract §7.3's
// macrocell ranges), so a brick kept in a BrickCache pays for it once. A copy starts empty
// (it may be given other voxels); thread-safe, as a cached brick may serve two renderers.
class MacrocellSlot {
 public:
  MacrocellSlot() = default;
  MacrocellSlot(const MacrocellSlot&) {}
  MacrocellSlot& operator=(const MacrocellSlot&) {
    std::lock_guard lock(mutex_);
    value_.reset();
    return *this;
  }
  // The kept value when `valid` accepts it, else make()'s, kept.
  template <typename Valid, typename Make>
  std::shared_ptr<const MacrocellRanges> get_or_make(Valid&& valid, Make&& make) const {
    std::lock_guard lock(mutex_);
    if (!value_ || !valid(*value_)) value_ = make();
    return value_;
  }

 private:
  mutable std::mutex mutex_;
  mutable std::shared_ptr<const MacrocellRanges> value_;
};

struct BrickData {
  Index3 brick{0, 0, 0};
  GridBox points;  // which grid points `voxels` holds (of pyramid level `level`'s grid)
  int level = 0;   // contract §13: 0 = the volume itself
  VoxelType type = VoxelType::UInt8;
  std::vector<std::byte> voxels;
  MacrocellSlot macrocells;  // filled by host/render/macrocells.h on first use
};

// Reads the grid points of `brick` plus `ghost` layers each side (contract §5, clipped to the
// grid); at `level` > 0 (contract §13) those of that pyramid level, which `volume` then is.
BrickData load_brick(const VolumeSource& volume, const BrickGrid& grid, const Index3& brick, int ghost = 0,
                     int level = 0);

// Throws bc::Error unless `data` holds exactly the points of brick `brick` with `ghost` layers
// at its level: a renderer given fewer would read outside its buffer, a stale brick a wrong image.
void require_points(const BrickData& data, const BrickGrid& grid, const Index3& brick, int ghost);

}  // namespace bc
