#pragma once
// Work a scene does not need (SPEC §7, skipped bricks): a brick whose values all map to zero
// opacity, and a brick whose whole footprint is already opaque when it becomes combinable.
#include <span>

#include "host/render/frame_setup.h"
#include "host/volume/brick_ranges.h"

namespace bc {

// True when no sample of the brick can have opacity: its values' normalised range (SPEC §1,
// infinities as lo and hi) meets only zero opacity in the transfer function (SPEC §2).
bool brick_is_empty(const BrickValueRange& range, const FrameSetup& frame);

// True when early termination is on and every pixel's accumulated alpha is at least tau: every
// ray would stop at its first sample of the brick (SPEC §4).
bool footprint_is_opaque(std::span<const float> alpha, double tau);

}  // namespace bc
