#pragma once
// contract §5: the pixel rectangle a brick's tile covers.
#include "host/render/frame_setup.h"
#include "host/render/tile.h"
#include "host/volume/brick_grid.h"

namespace bc {

TileRect tile_footprint(const FrameSetup& frame, const BrickGrid& grid, const Index3& brick);

}  // namespace bc
