#pragma once
// HDF5 datasets written through the HDF5 C API as h5py and simulation codes write them (C order:
// shape (z, y, x), the last axis fastest), for the HDF5, chunked-format and command-line tests.
#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>

#include "host/volume/voxel_type.h"

namespace bc::test {

struct H5Write {
  std::string name = "/volume";               // groups in the name are created as needed
  std::array<std::int64_t, 3> dims{5, 4, 3};  // x, y, z (written as shape (z, y, x))
  VoxelType type = VoxelType::UInt16;
  bool big_endian = false;
  std::optional<std::array<std::uint64_t, 3>> chunk;  // z, y, x
  int gzip = -1;                                      // deflate level, -1: none
  std::optional<std::array<double, 3>> spacing_zyx;   // a 3-double attribute of the dataset
  std::string spacing_name = "spacing";
};

// Writes `voxels` (x fastest, native byte order, dims of `w`) as dataset `w.name` of `path`,
// creating the file or adding to it when `append`. Throws std::runtime_error when HDF5 fails or
// the voxel count does not match the dims.
void write_h5(const std::filesystem::path& path, const H5Write& w, std::span<const std::byte> voxels,
              bool append = false);

}  // namespace bc::test
