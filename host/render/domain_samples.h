#pragma once
// How many samples the frame's rays take in the whole volume (contract §4) with nothing skipped and
// no early termination: the baseline that "samples saved" (skipping, alpha passing and early
// termination together) is counted against.
#include <cstdint>

#include "host/render/frame_setup.h"

namespace bc {

std::int64_t samples_in_domain(const FrameSetup& frame);

}  // namespace bc
