#pragma once
// contract §2's transfer function in float, the one arithmetic both casters evaluate (the CPU
// caster and the Vulkan shader's `transfer`): segment m is where exactly m points lie at or
// below s, its colour value + (s - s0) slope. Segment 0 (below the first point) and segment n
// (from the last point on) are constant; so is a segment between two points at the same s.
#include <vector>

#include "host/scene/transfer_function.h"

namespace bc {

struct alignas(16) TfSegment {
  float value[4] = {0, 0, 0, 0};  // straight r, g, b, a at s0
  float slope[4] = {0, 0, 0, 0};  // per unit of s
  float s0 = 0;                   // float(s) of the point that opens the segment (0 for segment 0)
};

// n + 1 segments for n points (one all-zero segment when there are none).
std::vector<TfSegment> tf_segments(const TransferFunction& tf);

}  // namespace bc
