#pragma once
// NIfTI-1 (.nii, .nii.gz), NRRD (.nrrd, .nhdr) and MetaImage (.mhd, .mha) through ITK's ImageIO
// layer. ITK stays inside itk_volume_source.cpp (it is slow to compile).
#include <array>
#include <memory>
#include <string>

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

// What `brickcast info` shows of a file's header beyond VolumeInfo (contract §1 ignores the
// direction matrix: these are for the user, never for rendering).
struct FileHeaderFacts {
  std::string format;      // "NIfTI-1", "NRRD", "MetaImage"
  std::string byte_order;  // "little", "big" or "not applicable" (one-byte voxels)
  std::string encoding;    // "raw" (read in place) or "compressed/decoded" (decoded whole into memory)
  // direction[a]: grid axis a's unit vector in ITK's LPS world (+x left, +y posterior, +z superior).
  std::array<std::array<double, 3>, 3> direction{};
  std::string orientation;  // the nearest LPS letters of the three grid axes, e.g. "LPS", "RAS"
};
FileHeaderFacts read_file_header_facts(const VolumeSpec& spec);

}  // namespace bc
