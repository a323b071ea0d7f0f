#pragma once
// NIfTI-1 (.nii, .nii.gz), NRRD (.nrrd, .nhdr) and MetaImage (.mhd, .mha) through ITK's ImageIO
// layer. ITK stays inside itk_volume_source.cpp (it is slow to compile).
#include <memory>

#include "host/volume/volume_source.h"
#include "host/volume/volume_spec.h"

namespace bc {

// Opens spec.path (spec.kind == File). Raw-encoded data is read from the file box by box;
// compressed data is decoded once into memory, in the file's own type. Throws bc::Error naming
// the file and the problem.
std::unique_ptr<VolumeSource> open_file_volume(const VolumeSpec& spec);

// The header of spec.path (dims, spacing, origin, type, with the scene's overrides), without
// reading or decoding its voxels.
VolumeInfo read_file_volume_info(const VolumeSpec& spec);

}  // namespace bc
