#pragma once
// The scene's `volume` key, parsed (scene/scene_parser.cpp) and with paths made absolute.
#include <bit>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include <glm/vec3.hpp>

#include "host/volume/grid_box.h"
#include "host/volume/voxel_type.h"

namespace bc {

struct VolumeSpec {
  // Hdf5, Zarr, Dicom: chunked and sliced formats read box by box (hdf5_volume_source.h,
  // zarr_volume_source.h, dicom_volume_source.h).
  enum class Kind { File, Raw, Procedural, Hdf5, Zarr, Dicom };
  Kind kind = Kind::Procedural;
  std::filesystem::path path;                // File, Raw, Hdf5 (the file), Zarr and Dicom (a folder)
  std::string dataset;                       // Hdf5: the dataset's path ("/fields/density"); "" = the only 3-D one
  std::int64_t level = 0;                    // Zarr: the OME-Zarr multiscale level (0 = full resolution)
  bool axes_xyz = false;                     // Hdf5, Zarr: the scene's "axes": "xyz" (reversed_axes.h)
  std::string series;                        // Dicom: the SeriesInstanceUID ("" = the folder's only series)
  std::string procedural;                    // Procedural: "shepp-logan" | "marschner-lobb"
  Index3 dims{0, 0, 0};                      // Raw, Procedural
  VoxelType type = VoxelType::UInt8;         // Raw, Procedural
  std::endian endian = std::endian::little;  // Raw
  std::int64_t header_bytes = 0;             // Raw: bytes before the first voxel
  std::optional<glm::dvec3> spacing;         // overrides the file's
  std::optional<glm::dvec3> origin;          // overrides the file's
};

}  // namespace bc
