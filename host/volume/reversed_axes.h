#pragma once
// The scene's `"axes": "xyz"` for Zarr and HDF5 (issue #14): both store C order, read as numpy's
// (z, y, x) with the last axis x; a file written the other way round (Fortran codes, an array
// saved as [x][y][z]) names its axes "xyz" and this view swaps the first and last axes back:
// dims, spacing, origin and every box read.
#include <memory>

#include "host/volume/volume_source.h"

namespace bc {

struct VolumeSpec;

// `inner`'s grid with axes 0 and 2 exchanged, then `spec`'s spacing/origin overrides applied (in
// the reversed axes). Its default window is inner's (the same values).
std::unique_ptr<VolumeSource> reverse_axes(std::unique_ptr<VolumeSource> inner, const VolumeSpec& spec);

}  // namespace bc
