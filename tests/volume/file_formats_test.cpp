// NIfTI-1, NRRD and MetaImage files written by hand read back exactly, for every voxel type,
// encoding and layout (attached, detached, compressed, big-endian).
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "host/error.h"
#include "host/volume/volume_source.h"
#include "host/volume/volume_spec.h"
#include "test_files.h"

namespace bc {
namespace {

using test::Bytes;
namespace fs = std::filesystem;

constexpr VoxelType kTypes[] = {VoxelType::UInt8, VoxelType::UInt16, VoxelType::Int16, VoxelType::Float32};
const Index3 kDims{11, 6, 4};
const glm::dvec3 kSpacing{0.5, 1.25, 2.0};

std::string join(const Index3& d) {
  return std::to_string(d[0]) + " " + std::to_string(d[1]) + " " + std::to_string(d[2]);
}

// Writes one layout of `voxels` and returns the file to open.
using Writer = fs::path (*)(const test::TempDir&, VoxelType, const Bytes& voxels);

fs::path nifti(const test::TempDir& dir, VoxelType t, const Bytes& v) {
  const auto p = dir / "v.nii";
  test::write_file(p, test::concat(test::nifti_header({kDims[0], kDims[1], kDims[2], 1}, 3, test::nifti_datatype(t),
                                                      8 * static_cast<int>(voxel_size(t)), kSpacing),
                                   v));
  return p;
}
fs::path nifti_big_endian(const test::TempDir& dir, VoxelType t, const Bytes& v) {
  const auto p = dir / "big.nii";
  test::write_file(p, test::concat(test::nifti_header({kDims[0], kDims[1], kDims[2], 1}, 3, test::nifti_datatype(t),
                                                      8 * static_cast<int>(voxel_size(t)), kSpacing, true),
                                   test::to_big_endian(v, t)));
  return p;
}
fs::path nifti_gz(const test::TempDir& dir, VoxelType t, const Bytes& v) {
  const auto p = dir / "v.nii.gz";
  test::write_file(
      p, test::gzip(test::concat(test::nifti_header({kDims[0], kDims[1], kDims[2], 1}, 3, test::nifti_datatype(t),
                                                    8 * static_cast<int>(voxel_size(t)), kSpacing),
                                 v)));
  return p;
}

std::string nrrd_header(VoxelType t, const std::string& encoding, const std::string& endian,
                        const std::string& data_file) {
  std::ostringstream h;
  h << "NRRD0004\n# written by the brickcast tests\ntype: " << test::nrrd_type(t)
    << "\ndimension: 3\nspace: left-posterior-superior\nsizes: " << join(kDims) << "\nspace directions: ("
    << kSpacing[0] << ",0,0) (0," << kSpacing[1] << ",0) (0,0," << kSpacing[2]
    << ")\nspace origin: (1,-2,3.5)\nkinds: domain domain domain\nendian: " << endian << "\nencoding: " << encoding
    << "\n";
  if (!data_file.empty()) h << "data file: " << data_file << "\n";
  return h.str();
}
fs::path nrrd_raw(const test::TempDir& dir, VoxelType t, const Bytes& v) {
  const auto p = dir / "v.nrrd";
  test::write_file(p, test::concat(test::as_bytes(nrrd_header(t, "raw", "little", "") + "\n"), v));
  return p;
}
fs::path nrrd_raw_big_endian(const test::TempDir& dir, VoxelType t, const Bytes& v) {
  const auto p = dir / "big.nrrd";
  test::write_file(p, test::concat(test::as_bytes(nrrd_header(t, "raw", "big", "") + "\n"), test::to_big_endian(v, t)));
  return p;
}
fs::path nrrd_gzip(const test::TempDir& dir, VoxelType t, const Bytes& v) {
  const auto p = dir / "gz.nrrd";
  test::write_file(p, test::concat(test::as_bytes(nrrd_header(t, "gzip", "little", "") + "\n"), test::gzip(v)));
  return p;
}
fs::path nhdr_detached_raw(const test::TempDir& dir, VoxelType t, const Bytes& v) {
  const auto p = dir / "v.nhdr";
  test::write_file(p, test::as_bytes(nrrd_header(t, "raw", "little", "v.raw")));
  test::write_file(dir / "v.raw", v);
  return p;
}
fs::path nhdr_detached_gzip(const test::TempDir& dir, VoxelType t, const Bytes& v) {
  const auto p = dir / "gz.nhdr";
  test::write_file(p, test::as_bytes(nrrd_header(t, "gzip", "little", "gz.raw.gz")));
  test::write_file(dir / "gz.raw.gz", test::gzip(v));
  return p;
}

std::string meta_header(VoxelType t, bool msb, const std::string& extra, const std::string& data_file) {
  std::ostringstream h;
  h << "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = " << (msb ? "True" : "False") << "\n"
    << extra << "Offset = 1 -2 3.5\nElementSpacing = " << kSpacing[0] << " " << kSpacing[1] << " " << kSpacing[2]
    << "\nDimSize = " << join(kDims) << "\nElementType = " << test::meta_type(t) << "\nElementDataFile = " << data_file
    << "\n";
  return h.str();
}
fs::path mha(const test::TempDir& dir, VoxelType t, const Bytes& v) {
  const auto p = dir / "v.mha";
  test::write_file(p, test::concat(test::as_bytes(meta_header(t, false, "", "LOCAL")), v));
  return p;
}
fs::path mha_big_endian(const test::TempDir& dir, VoxelType t, const Bytes& v) {
  const auto p = dir / "big.mha";
  test::write_file(p, test::concat(test::as_bytes(meta_header(t, true, "", "LOCAL")), test::to_big_endian(v, t)));
  return p;
}
fs::path mha_compressed(const test::TempDir& dir, VoxelType t, const Bytes& v) {
  const auto p = dir / "z.mha";
  const Bytes z = test::zlib_deflate(v);
  test::write_file(
      p, test::concat(
             test::as_bytes(meta_header(
                 t, false, "CompressedData = True\nCompressedDataSize = " + std::to_string(z.size()) + "\n", "LOCAL")),
             z));
  return p;
}
fs::path mhd_raw(const test::TempDir& dir, VoxelType t, const Bytes& v) {
  const auto p = dir / "v.mhd";
  test::write_file(p, test::as_bytes(meta_header(t, false, "", "v.raw")));
  test::write_file(dir / "v.raw", v);
  return p;
}

struct Layout {
  const char* name;
  Writer write;
  bool origin_from_header;  // the NIfTI files carry no qform/sform, so their origin is 0
  bool streamed;            // uncompressed: boxes come straight from the file
};

const Layout kLayouts[] = {
    {"nii", nifti, false, true},
    {"nii_big_endian", nifti_big_endian, false, true},
    {"nii_gz", nifti_gz, false, false},
    {"nrrd_raw", nrrd_raw, true, true},
    {"nrrd_raw_big_endian", nrrd_raw_big_endian, true, true},
    {"nrrd_gzip", nrrd_gzip, true, false},
    {"nhdr_detached_raw", nhdr_detached_raw, true, true},
    {"nhdr_detached_gzip", nhdr_detached_gzip, true, false},
    {"mha", mha, true, true},
    {"mha_big_endian", mha_big_endian, true, true},
    {"mha_compressed", mha_compressed, true, false},
    {"mhd_raw", mhd_raw, true, true},
};

class FileFormat : public testing::TestWithParam<std::tuple<Layout, VoxelType>> {};

TEST_P(FileFormat, ReadsBackWhatWasWrittenWithHeaderGeometryAndOwnType) {
  const auto& [layout, type] = GetParam();
  test::TempDir dir;
  const Bytes voxels = test::make_voxels(kDims, type);
  const fs::path path = layout.write(dir, type, voxels);
  auto v = open_volume(test::file_spec(path));
  EXPECT_EQ(v->info().dims, kDims);
  EXPECT_EQ(v->info().type, type);
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(v->info().spacing[a], kSpacing[a], 1e-6);
  if (layout.origin_from_header) {
    EXPECT_NEAR(v->info().origin[0], 1.0, 1e-9);
    EXPECT_NEAR(v->info().origin[1], -2.0, 1e-9);
    EXPECT_NEAR(v->info().origin[2], 3.5, 1e-9);
  }
  EXPECT_EQ(test::read_all(*v), voxels);
  const GridBox box{{3, 1, 1}, {9, 5, 3}};
  EXPECT_EQ(test::read_box(*v, box), test::cut(voxels, kDims, box, voxel_size(type)));
  EXPECT_EQ(v->describe(), path.filename().string() + " 11x6x4 " + std::string(to_string(type)));
}

TEST_P(FileFormat, SceneSpacingAndOriginOverrideTheHeader) {
  const auto& [layout, type] = GetParam();
  test::TempDir dir;
  VolumeSpec spec = test::file_spec(layout.write(dir, type, test::make_voxels(kDims, type)));
  spec.spacing = glm::dvec3(3, 4, 5);
  spec.origin = glm::dvec3(-7, 8, -9);
  auto v = open_volume(spec);
  EXPECT_EQ(v->info().spacing, glm::dvec3(3, 4, 5));
  EXPECT_EQ(v->info().origin, glm::dvec3(-7, 8, -9));
}

TEST_P(FileFormat, UncompressedDataIsReadFromTheFileAndCompressedDataIsDecodedOnce) {
  // Overwrite the file's last voxel after opening: a source that reads boxes from the file sees
  // the change, one that decoded the volume into memory does not.
  const auto& [layout, type] = GetParam();
  test::TempDir dir;
  const Bytes voxels = test::make_voxels(kDims, type);
  const fs::path path = layout.write(dir, type, voxels);
  auto v = open_volume(test::file_spec(path));
  fs::path data = path;
  for (const char* detached : {"v.raw", "gz.raw.gz"})
    if (fs::exists(dir / detached)) data = dir / detached;
  Bytes bytes(fs::file_size(data));
  {
    std::ifstream in(data, std::ios::binary);
    in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  }
  const std::size_t vs = voxel_size(type);
  // Byte-wise complement of the last voxel: a change whatever the byte order.
  for (std::size_t i = bytes.size() - vs; i < bytes.size(); ++i) bytes[i] = ~bytes[i];
  test::write_file(data, bytes);
  const GridBox last{{kDims[0] - 1, kDims[1] - 1, kDims[2] - 1}, kDims};
  const Bytes expected(voxels.end() - static_cast<std::ptrdiff_t>(vs), voxels.end());
  if (layout.streamed) {
    EXPECT_NE(test::read_box(*v, last), expected);
  } else {
    EXPECT_EQ(test::read_box(*v, last), expected);
  }
}

INSTANTIATE_TEST_SUITE_P(AllLayoutsAndTypes, FileFormat,
                         testing::Combine(testing::ValuesIn(kLayouts), testing::ValuesIn(kTypes)),
                         [](const auto& info) {
                           return std::string(std::get<0>(info.param).name) + "_" +
                                  std::string(to_string(std::get<1>(info.param)));
                         });

}  // namespace
}  // namespace bc
