// Bad volume files: each gives a bc::Error naming the file and the problem, never a crash and
// never an allocation sized by an unchecked header.
#include <gtest/gtest.h>

#include <sstream>

#include "host/error.h"
#include "host/volume/volume_source.h"
#include "host/volume/volume_spec.h"
#include "test_files.h"

namespace bc {
namespace {

using test::Bytes;
namespace fs = std::filesystem;

using test::open_error;

#define EXPECT_ERROR(path, text)                                                               \
  do {                                                                                         \
    const std::string e_ = open_error(path);                                                   \
    EXPECT_EQ(e_.rfind("file " + (path).string() + ": ", 0), 0u) << e_;                        \
    EXPECT_NE(e_.find(text), std::string::npos) << "expected \"" << (text) << "\" in: " << e_; \
  } while (0)

Bytes nii_header(std::array<std::int64_t, 4> dims, int ndim, int datatype, int bitpix) {
  return test::nifti_header(dims, ndim, datatype, bitpix, {1, 1, 1});
}

std::string nrrd(const std::string& type, const std::string& sizes, const std::string& encoding,
                 const std::string& data_file = "", int dimension = 3) {
  std::string h = "NRRD0004\ntype: " + type + "\ndimension: " + std::to_string(dimension) + "\nsizes: " + sizes +
                  "\nendian: little\nencoding: " + encoding + "\n";
  if (!data_file.empty()) h += "data file: " + data_file + "\n";
  return h;
}

std::string meta(const std::string& type, const std::string& dims, const std::string& data_file,
                 const std::string& extra = "") {
  return "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\n" + extra +
         "DimSize = " + dims + "\nElementType = " + type + "\nElementDataFile = " + data_file + "\n";
}

TEST(BadFile, MissingFileIsNamed) {
  test::TempDir dir;
  EXPECT_EQ(open_error(dir / "nothing.nii"), "file " + (dir / "nothing.nii").string() + ": no such file");
}

TEST(BadFile, UnknownExtensionIsRefused) {
  test::TempDir dir;
  test::write_file(dir / "v.vtk", Bytes(16));
  EXPECT_ERROR(dir / "v.vtk", "unknown extension '.vtk'");
}

TEST(BadFile, GarbageWithAKnownExtensionIsNotReadable) {
  test::TempDir dir;
  test::write_file(dir / "v.nii", test::as_bytes(std::string(400, 'x')));
  EXPECT_ERROR(dir / "v.nii", "not a readable NIfTI-1 file");
  test::write_file(dir / "v.nrrd", test::as_bytes("hello\n"));
  EXPECT_ERROR(dir / "v.nrrd", "not a readable NRRD file");
}

TEST(BadFile, TruncatedNiftiReportsExpectedAndFoundBytes) {
  test::TempDir dir;
  test::write_file(dir / "t.nii", test::concat(nii_header({4, 4, 4, 1}, 3, 512, 16), Bytes(100)));
  EXPECT_ERROR(dir / "t.nii", "truncated data: expected 480 bytes, found 452");
}

TEST(BadFile, TruncatedGzipNiftiIsRefused) {
  test::TempDir dir;
  const Bytes whole =
      test::gzip(test::concat(nii_header({16, 16, 16, 1}, 3, 2, 8), test::make_voxels({16, 16, 16}, VoxelType::UInt8)));
  test::write_file(dir / "t.nii.gz",
                   Bytes(whole.begin(), whole.begin() + static_cast<std::ptrdiff_t>(whole.size() / 2)));
  EXPECT_ERROR(dir / "t.nii.gz", "truncated data: expected 4448 bytes, found ");
}

TEST(BadFile, TruncatedCompressedMetaImageIsRefused) {
  test::TempDir dir;
  const Bytes z = test::zlib_deflate(test::make_voxels({16, 16, 16}, VoxelType::UInt16));
  const std::string h = meta("MET_USHORT", "16 16 16", "LOCAL",
                             "CompressedData = True\nCompressedDataSize = " + std::to_string(z.size()) + "\n");
  test::write_file(
      dir / "t.mha",
      test::concat(test::as_bytes(h), Bytes(z.begin(), z.begin() + static_cast<std::ptrdiff_t>(z.size() / 2))));
  EXPECT_ERROR(dir / "t.mha", "truncated");
}

TEST(BadFile, TruncatedNrrdRawAndGzipAreRefused) {
  test::TempDir dir;
  test::write_file(dir / "t.nrrd", test::concat(test::as_bytes(nrrd("int16", "5 4 3", "raw") + "\n"), Bytes(50)));
  const auto header = static_cast<std::int64_t>(nrrd("int16", "5 4 3", "raw").size() + 1);
  EXPECT_ERROR(dir / "t.nrrd", "truncated data: expected " + std::to_string(header + 120) + " bytes, found " +
                                   std::to_string(header + 50));
  const Bytes gz = test::gzip(test::make_voxels({5, 4, 3}, VoxelType::Int16));
  test::write_file(dir / "g.nrrd",
                   test::concat(test::as_bytes(nrrd("int16", "5 4 3", "gzip") + "\n"),
                                Bytes(gz.begin(), gz.begin() + static_cast<std::ptrdiff_t>(gz.size() / 2))));
  EXPECT_ERROR(dir / "g.nrrd", "truncated");
  // A stream cut after a few bytes of highly compressible data slips past NrrdIO.
  const Bytes zeros = test::gzip(Bytes(120));
  test::write_file(dir / "z.nrrd", test::concat(test::as_bytes(nrrd("int16", "5 4 3", "gzip") + "\n"),
                                                Bytes(zeros.begin(), zeros.begin() + 20)));
  EXPECT_ERROR(dir / "z.nrrd", "truncated data: the gzip stream ends early");
}

TEST(BadFile, TruncatedMetaImageLocalAndDetachedAreRefused) {
  test::TempDir dir;
  const std::string h = meta("MET_FLOAT", "4 4 4", "LOCAL");
  test::write_file(dir / "t.mha", test::concat(test::as_bytes(h), Bytes(200)));
  EXPECT_ERROR(dir / "t.mha", "truncated data: expected " + std::to_string(h.size() + 256) + " bytes, found " +
                                  std::to_string(h.size() + 200));
  test::write_file(dir / "t.mhd", test::as_bytes(meta("MET_FLOAT", "4 4 4", "t.raw")));
  test::write_file(dir / "t.raw", Bytes(255));
  const std::string e = open_error(dir / "t.mhd");
  EXPECT_NE(e.find("file " + (dir / "t.raw").string() + ": truncated data: expected 256 bytes, found 255"),
            std::string::npos)
      << e;
}

TEST(BadFile, UnsupportedVoxelTypesAreNamed) {
  test::TempDir dir;
  test::write_file(dir / "i32.nii", test::concat(nii_header({2, 2, 2, 1}, 3, 8, 32), Bytes(32)));
  EXPECT_ERROR(dir / "i32.nii", "unsupported voxel type int32");
  test::write_file(dir / "f64.nii", test::concat(nii_header({2, 2, 2, 1}, 3, 64, 64), Bytes(64)));
  EXPECT_ERROR(dir / "f64.nii", "unsupported voxel type float64");
  test::write_file(dir / "rgb.nii", test::concat(nii_header({2, 2, 2, 1}, 3, 128, 24), Bytes(24)));
  EXPECT_ERROR(dir / "rgb.nii", "unsupported voxel type");
  test::write_file(dir / "d.nrrd", test::concat(test::as_bytes(nrrd("double", "2 2 2", "raw") + "\n"), Bytes(64)));
  EXPECT_ERROR(dir / "d.nrrd", "unsupported voxel type float64");
  test::write_file(dir / "i.mha", test::concat(test::as_bytes(meta("MET_INT", "2 2 2", "LOCAL")), Bytes(32)));
  EXPECT_ERROR(dir / "i.mha", "unsupported voxel type int32");
}

TEST(BadFile, FourDimensionalAndTwoDimensionalImagesAreRefused) {
  test::TempDir dir;
  test::write_file(dir / "4d.nii", test::concat(nii_header({2, 2, 2, 3}, 4, 2, 8), Bytes(24)));
  EXPECT_ERROR(dir / "4d.nii", "only 3-D volumes are supported");
  test::write_file(dir / "2d.nrrd", test::concat(test::as_bytes(nrrd("uint8", "4 4", "raw", "", 2) + "\n"), Bytes(16)));
  EXPECT_ERROR(dir / "2d.nrrd", "2-D image");
}

TEST(BadFile, Size1AxisIsRefused) {
  test::TempDir dir;
  test::write_file(dir / "flat.nrrd", test::concat(test::as_bytes(nrrd("uint8", "4 4 1", "raw") + "\n"), Bytes(16)));
  EXPECT_ERROR(dir / "flat.nrrd", "a size-1 axis has no cells");
}

TEST(BadFile, HeaderClaiming2To40VoxelsIsRefusedBeforeAnyAllocation) {
  // 16384 x 8192 x 8192 = 2^40. Raw data is never allocated (boxes come from the file), so the
  // size check refuses it; compressed data would have to be decoded, so the memory limit does.
  test::TempDir dir;
  test::write_file(dir / "huge.nii", test::concat(nii_header({16384, 8192, 8192, 1}, 3, 2, 8), Bytes(64)));
  EXPECT_ERROR(dir / "huge.nii", "truncated data: expected 1099511628128 bytes, found 416");
  test::write_file(dir / "huge.nii.gz",
                   test::gzip(test::concat(nii_header({16384, 8192, 8192, 1}, 3, 2, 8), Bytes(64))));
  EXPECT_ERROR(dir / "huge.nii.gz", "would decode to 1099511627776 bytes, more than the 16 GiB limit");
  test::write_file(dir / "huge.nrrd", test::concat(test::as_bytes(nrrd("uint8", "1024 1024 1048576", "gzip") + "\n"),
                                                   test::gzip(Bytes(64))));
  EXPECT_ERROR(dir / "huge.nrrd", "would decode to 1099511627776 bytes");
  test::write_file(dir / "huge.mha",
                   test::concat(test::as_bytes(meta("MET_UCHAR", "1024 1024 1048576", "LOCAL")), Bytes(64)));
  EXPECT_ERROR(dir / "huge.mha", "truncated data: expected");
}

TEST(BadFile, MissingDetachedDataFileIsNamed) {
  test::TempDir dir;
  test::write_file(dir / "a.nhdr", test::as_bytes(nrrd("uint8", "4 4 4", "raw", "gone.raw")));
  EXPECT_ERROR(dir / "a.nhdr", "detached data file " + (dir / "gone.raw").string() + " is missing");
  test::write_file(dir / "b.nhdr", test::as_bytes(nrrd("uint8", "4 4 4", "gzip", "gone.raw.gz")));
  EXPECT_ERROR(dir / "b.nhdr", "detached data file " + (dir / "gone.raw.gz").string() + " is missing");
  test::write_file(dir / "c.mhd", test::as_bytes(meta("MET_UCHAR", "4 4 4", "gone.raw")));
  EXPECT_ERROR(dir / "c.mhd", "detached data file " + (dir / "gone.raw").string() + " is missing");
}

TEST(BadFile, NonPositiveSpacingFromTheSceneIsRefused) {
  test::TempDir dir;
  test::write_file(dir / "v.mha", test::concat(test::as_bytes(meta("MET_UCHAR", "2 2 2", "LOCAL")), Bytes(8)));
  VolumeSpec spec = test::file_spec(dir / "v.mha");
  spec.spacing = glm::dvec3(1, -1, 1);
  const std::string e = test::error_of([&] { open_volume(spec); });
  EXPECT_NE(e.find("spacing along y must be finite and > 0"), std::string::npos) << e;
}

}  // namespace
}  // namespace bc
