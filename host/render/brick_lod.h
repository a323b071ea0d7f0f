#pragma once
// contract §13's per-brick level of detail: the coarsest pyramid level whose voxel still covers
// at most lod_pixel_ratio pixels at the brick's nearest point. One rule for every renderer, the
// local frame and the manager.
#include "host/render/frame_setup.h"
#include "host/volume/brick_grid.h"

namespace bc {

// The level of `brick` this frame (0 when render.lod_max_level is 0).
int brick_lod_level(const FrameSetup& frame, const BrickGrid& grid, const Index3& brick);

// `frame` on the grid of pyramid level `level` (its dims, 2^level times the spacing), for what a
// brick of that level derives on its own grid: §10's gradients (contract §13). Level 0: `frame`.
FrameSetup level_frame(const FrameSetup& frame, int level);

}  // namespace bc
