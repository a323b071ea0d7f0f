#pragma once
// The ground truth: contract §1–4 in double precision on the unsplit volume, one ray per pixel,
// no shortcuts beyond the early termination the scene asks for.
#include <cstdint>

#include "host/render/frame_setup.h"
#include "host/render/image.h"

namespace bc {

class VolumeSource;

struct ReferenceResult {
  Image image;  // premultiplied, before the background
  std::uint64_t samples = 0;
};

// Reads the whole volume (the reference is for verification, not for large data).
ReferenceResult render_reference(const FrameSetup& frame, const VolumeSource& volume);

}  // namespace bc
