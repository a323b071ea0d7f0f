// Raw volumes described by the scene: read back, byte order, header bytes, size checks.
#include <gtest/gtest.h>

#include "host/error.h"
#include "host/volume/volume_source.h"
#include "host/volume/volume_spec.h"
#include "test_files.h"

namespace bc {
namespace {

using test::Bytes;

VolumeSpec raw_spec(const std::filesystem::path& path, Index3 dims, VoxelType type, std::endian endian,
                    std::int64_t header) {
  VolumeSpec spec;
  spec.kind = VolumeSpec::Kind::Raw;
  spec.path = path;
  spec.dims = dims;
  spec.type = type;
  spec.endian = endian;
  spec.header_bytes = header;
  return spec;
}

constexpr VoxelType kTypes[] = {VoxelType::UInt8, VoxelType::UInt16, VoxelType::Int16, VoxelType::Float32};

TEST(RawVolume, ReadsBackWhatWasWrittenForEveryTypeAndByteOrder) {
  test::TempDir dir;
  const Index3 dims{13, 7, 5};
  for (VoxelType type : kTypes)
    for (std::endian endian : {std::endian::little, std::endian::big}) {
      const Bytes voxels = test::make_voxels(dims, type);
      const Bytes on_disk = endian == std::endian::big ? test::to_big_endian(voxels, type) : voxels;
      const auto path = dir / "v.raw";
      test::write_file(path, test::concat(Bytes(17, std::byte{0xAB}), on_disk));
      auto v = open_volume(raw_spec(path, dims, type, endian, 17));
      EXPECT_EQ(v->info().dims, dims);
      EXPECT_EQ(v->info().type, type);
      EXPECT_EQ(test::read_all(*v), voxels) << to_string(type) << (endian == std::endian::big ? " big" : " little");
    }
}

TEST(RawVolume, EveryBoxShapeReadsTheSameAsTheWholeVolume) {
  // Rows, spans of rows, whole-row slabs and whole slabs take different (coalesced) read paths.
  test::TempDir dir;
  const Index3 dims{9, 6, 5};
  const Bytes voxels = test::make_voxels(dims, VoxelType::UInt16);
  test::write_file(dir / "v.raw", test::to_big_endian(voxels, VoxelType::UInt16));
  auto v = open_volume(raw_spec(dir / "v.raw", dims, VoxelType::UInt16, std::endian::big, 0));
  for (const GridBox& box :
       {GridBox{{2, 1, 1}, {5, 4, 3}}, GridBox{{0, 2, 1}, {9, 5, 4}}, GridBox{{0, 0, 2}, {9, 6, 5}},
        GridBox{{8, 5, 4}, {9, 6, 5}}, GridBox{{0, 0, 0}, {9, 1, 5}}, GridBox{{3, 2, 0}, {7, 3, 5}},
        GridBox{{1, 0, 0}, {8, 6, 5}}})
    EXPECT_EQ(test::read_box(*v, box), test::cut(voxels, dims, box, 2));
}

TEST(RawVolume, SceneSpacingAndOriginAreUsed) {
  test::TempDir dir;
  test::write_file(dir / "v.raw", Bytes(8));
  VolumeSpec spec = raw_spec(dir / "v.raw", {2, 2, 2}, VoxelType::UInt8, std::endian::little, 0);
  spec.spacing = glm::dvec3(0.5, 0.25, 4);
  spec.origin = glm::dvec3(1, 2, 3);
  auto v = open_volume(spec);
  EXPECT_EQ(v->info().spacing, glm::dvec3(0.5, 0.25, 4));
  EXPECT_EQ(v->info().origin, glm::dvec3(1, 2, 3));
  EXPECT_EQ(v->describe(), "v.raw 2x2x2 uint8");
}

TEST(RawVolume, FileSmallerThanDimsTimesTypePlusHeaderIsTruncated) {
  test::TempDir dir;
  const auto path = dir / "short.raw";
  test::write_file(path, Bytes(100));
  const std::string e = test::error_of([&] {
    open_volume(raw_spec(path, {4, 4, 4}, VoxelType::UInt16, std::endian::little, 10));
  });
  EXPECT_NE(e.find("file " + path.string() + ": truncated data: expected 138 bytes, found 100"), std::string::npos)
      << e;
}

TEST(RawVolume, FileLargerThanDimsIsASizeMismatch) {
  test::TempDir dir;
  const auto path = dir / "long.raw";
  test::write_file(path, Bytes(130));
  const std::string e = test::error_of([&] {
    open_volume(raw_spec(path, {4, 4, 4}, VoxelType::UInt16, std::endian::little, 0));
  });
  EXPECT_NE(e.find("file " + path.string() + ": size mismatch: dims 4x4x4 uint16"), std::string::npos) << e;
  EXPECT_NE(e.find("need 128 bytes, the file has 130"), std::string::npos) << e;
}

TEST(RawVolume, MissingFileIsNamed) {
  test::TempDir dir;
  const auto path = dir / "absent.raw";
  const std::string e = test::error_of([&] {
    open_volume(raw_spec(path, {4, 4, 4}, VoxelType::UInt8, std::endian::little, 0));
  });
  EXPECT_EQ(e, "file " + path.string() + ": no such file");
}

TEST(RawVolume, DimsWhoseByteCountOverflowsAreRefusedBeforeReading) {
  test::TempDir dir;
  test::write_file(dir / "v.raw", Bytes(8));
  const std::int64_t big = std::int64_t{1} << 31;
  const std::string e = test::error_of([&] {
    open_volume(raw_spec(dir / "v.raw", {big, big, big}, VoxelType::Float32, std::endian::little, 0));
  });
  EXPECT_NE(e.find("size overflows 64-bit arithmetic"), std::string::npos) << e;
  const std::string e2 = test::error_of([&] {
    open_volume(raw_spec(dir / "v.raw", {1 << 14, 1 << 13, 1 << 13}, VoxelType::UInt8, std::endian::little, 0));
  });
  EXPECT_NE(e2.find("truncated data: expected 1099511627776 bytes, found 8"), std::string::npos) << e2;
}

TEST(RawVolume, Size1AxisIsRefused) {
  test::TempDir dir;
  test::write_file(dir / "v.raw", Bytes(4));
  const std::string e = test::error_of([&] {
    open_volume(raw_spec(dir / "v.raw", {2, 2, 1}, VoxelType::UInt8, std::endian::little, 0));
  });
  EXPECT_NE(e.find("axis z has fewer than 2 grid points (a size-1 axis has no cells)"), std::string::npos) << e;
}

}  // namespace
}  // namespace bc
