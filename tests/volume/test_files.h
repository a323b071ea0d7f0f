#pragma once
// Writers for the loader tests: every header is written by hand here, independently of the
// readers under test, into a temporary directory that is removed afterwards.
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "host/io/private_dir.h"
#include "host/volume/grid_box.h"
#include "host/volume/volume_source.h"
#include "host/volume/volume_spec.h"
#include "host/volume/voxel_type.h"

namespace bc::test {

using Bytes = std::vector<std::byte>;

// A scratch folder, removed with its files (host/io/private_dir.h).
struct TempDir : PrivateDir {
  TempDir() : PrivateDir("brickcast-volume") {}
};

// A recognisable little-endian (native) grid of `type`: distinct values, negatives for int16,
// fractions for float32.
Bytes make_voxels(const Index3& dims, VoxelType type);

Bytes to_big_endian(Bytes voxels, VoxelType type);
Bytes gzip(const Bytes& data);          // gzip stream (NIfTI .gz, NRRD gzip encoding)
Bytes zlib_deflate(const Bytes& data);  // zlib stream (MetaImage CompressedData)

Bytes as_bytes(const std::string& s);
Bytes concat(const Bytes& a, const Bytes& b);
void write_file(const std::filesystem::path& path, const Bytes& data);

// A NIfTI-1 single-file header (348 bytes + 4 extension bytes), vox_offset 352, no qform/sform.
// `datatype` is the NIfTI code (2 uint8, 4 int16, 16 float32, 512 uint16, ...).
Bytes nifti_header(const std::array<std::int64_t, 4>& dims, int ndim, int datatype, int bitpix,
                   const glm::dvec3& spacing, bool big_endian = false);
int nifti_datatype(VoxelType type);

std::string nrrd_type(VoxelType type);
std::string meta_type(VoxelType type);

VolumeSpec file_spec(const std::filesystem::path& path);

// The whole volume through read(), and one box of it.
Bytes read_box(const VolumeSource& source, const GridBox& box);
Bytes read_all(const VolumeSource& source);

// The grid points of `box` cut out of a whole-volume buffer.
Bytes cut(const Bytes& whole, const Index3& dims, const GridBox& box, std::size_t voxel_bytes);

// The bc::Error message that `f` throws ("" if it throws none).
template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

// The error opening `path` raises ("no error" when it opens).
inline std::string open_error(const std::filesystem::path& path) {
  return error_of([&] { open_volume(file_spec(path)); });
}

}  // namespace bc::test
