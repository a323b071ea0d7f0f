#pragma once
// Work a scene does not need (contract §7, skipped bricks): a brick whose values all map to zero
// opacity, and a brick whose whole footprint is already opaque when it becomes combinable.
#include <span>

#include "host/render/frame_setup.h"
#include "host/render/tile.h"
#include "host/volume/brick_grid.h"
#include "host/volume/brick_ranges.h"

namespace bc {

// True when no sample of the brick can have opacity: its values' normalised range (contract §1,
// infinities as lo and hi) meets only zero opacity in the transfer function (contract §2).
bool brick_is_empty(const BrickValueRange& range, const FrameSetup& frame);

// The same for brick `brick` of `grid`, given every brick's range: with pre-integration a
// segment's front scalar comes from p_{k-1}, up to ceil(step) layers outside the brick
// (contract §11), so the ranges of the neighbours within that reach count too. Callers use this.
bool brick_is_empty(std::span<const BrickValueRange> ranges, const BrickGrid& grid, const Index3& brick,
                    const FrameSetup& frame);

// True when early termination is on and every pixel of `rect` whose ray takes a sample in the
// brick has accumulated alpha >= tau: each such ray would stop at its first sample (contract §4).
// Pixels whose rays miss the brick are ignored: their alpha may still be growing, and the
// answer must not depend on when it is asked, once the brick is combinable.
bool footprint_is_opaque(const FrameSetup& frame, const BrickGrid& grid, const Index3& brick, const TileRect& rect,
                         std::span<const float> alpha);

}  // namespace bc
