// What fuzz_volume_header found (tests/fuzz/regressions/volume_header/): a few header bytes
// claiming a 2000x2000x1000 grid made the loader allocate the whole decoded volume (4-16 GB)
// before ITK found the data missing. Each is now a bc::Error naming the file, the dims and
// the bytes there are, before any allocation; well-formed files of the same kinds still open.
#include <gtest/gtest.h>

#include <array>
#include <cstring>
#include <limits>

#include "host/error.h"
#include "host/volume/volume_source.h"
#include "host/volume/volume_spec.h"
#include "test_files.h"

namespace bc {
namespace {

using test::Bytes;
namespace fs = std::filesystem;

using test::open_error;

// The message starts with the file and says what is wrong; `text` is a part of it.
void expect_refused(const fs::path& path, const std::string& text) {
  const std::string e = open_error(path);
  EXPECT_EQ(e.rfind("file " + path.string() + ": ", 0), 0u) << e;
  EXPECT_NE(e.find(text), std::string::npos) << "expected \"" << text << "\" in: " << e;
}

const std::string kHugeNrrd = "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2000 2000 1000\nencoding: ";
const std::string kHugeDims = "dims 2000x2000x1000 uint8 need 4000000000 bytes of voxels";

TEST(FuzzRegression, AsciiNrrdClaimingGigabytesIsRefused) {
  test::TempDir dir;
  test::write_file(dir / "v.nrrd", test::as_bytes(kHugeNrrd + "ascii\n\n1 2 3\n"));
  expect_refused(dir / "v.nrrd",
                 "truncated data: " + kHugeDims + ", which ascii data of 6 bytes (the file) cannot hold");
}

TEST(FuzzRegression, HexNrrdClaimingGigabytesIsRefused) {
  test::TempDir dir;
  test::write_file(dir / "v.nrrd", test::as_bytes(kHugeNrrd + "hex\n\n0a0b\n"));
  expect_refused(dir / "v.nrrd", "truncated data: " + kHugeDims + ", which hex data of 5 bytes (the file) cannot hold");
}

TEST(FuzzRegression, DetachedAsciiNrrdNamesItsDataFile) {
  test::TempDir dir;
  test::write_file(dir / "data.txt", test::as_bytes("1 2 3 4\n"));
  test::write_file(dir / "v.nhdr", test::as_bytes(kHugeNrrd + "ascii\ndata file: data.txt\n"));
  expect_refused(dir / "v.nhdr", "ascii data of 8 bytes (data file " + (dir / "data.txt").string() + ") cannot hold");
}

TEST(FuzzRegression, Bzip2NrrdIsRefused) {
  test::TempDir dir;
  test::write_file(dir / "v.nrrd", test::as_bytes(kHugeNrrd + "bzip2\n\nxx\n"));
  expect_refused(dir / "v.nrrd", "encoding bzip2: bzip2-encoded NRRD data is not supported");
}

TEST(FuzzRegression, NrrdHeaderLinesOfControlBytesOrGreatLengthAreRefusedBeforeItk) {
  // ITK's NrrdIO copies header lines into fixed error buffers: a LIST entry of NULs overflowed its heap.
  test::TempDir dir;
  std::string nuls = "data file: LIST\n" + std::string(150, '\0') + "v.nrrd\n";
  test::write_file(dir / "v.nrrd", test::as_bytes(kHugeNrrd + "raw\n" + nuls));
  expect_refused(dir / "v.nrrd", "NRRD header line 7 holds control byte 0");
  test::write_file(dir / "w.nrrd", test::as_bytes(kHugeNrrd + "raw\ncontent: " + std::string(300, 'x') + "\n\n"));
  expect_refused(dir / "w.nrrd", "NRRD header line 6 is longer than 255 characters");
}

TEST(FuzzRegression, ScaledNiftiClaimingGigabytesIsRefused) {
  // scl_slope 2: ITK decodes (and rescales to float32) instead of our reading it from the file.
  test::TempDir dir;
  Bytes h = test::nifti_header({2000, 2000, 1000, 1}, 3, 2, 8, {1, 1, 1});
  const float slope = 2.0f;
  std::memcpy(h.data() + 112, &slope, sizeof slope);
  test::write_file(dir / "v.nii", test::concat(h, Bytes(8)));
  expect_refused(dir / "v.nii",
                 "truncated data: dims 2000x2000x1000 need 4000000000 bytes of voxels (bitpix 8), the file has 8 after "
                 "its 352-byte header");
}

TEST(FuzzRegression, GzipNiftiWithAnOffsetWeCannotParseIsStillCounted) {
  // vox_offset 0: ITK takes the header, our own parser does not; the stream is counted anyway.
  test::TempDir dir;
  Bytes h = test::nifti_header({2000, 2000, 1000, 1}, 3, 2, 8, {1, 1, 1});
  const float offset = 0.0f;
  std::memcpy(h.data() + 108, &offset, sizeof offset);
  test::write_file(dir / "v.nii.gz", test::gzip(test::concat(h, Bytes(8))));
  expect_refused(dir / "v.nii.gz", "truncated data: expected 4000000000 bytes, but ");
  expect_refused(dir / "v.nii.gz", " compressed bytes decompress to at most ");
}

// Compressed data is bounded by deflate's 1032:1 before any of it is decompressed; a device
// (no size) is refused rather than read until the claimed gigabytes come.
TEST(FuzzRegression, GzipNrrdDataOnADeviceIsRefusedUnread) {
  test::TempDir dir;
  test::write_file(dir / "v.nhdr", test::as_bytes(kHugeNrrd + "gzip\ndata file: /dev/zero\n"));
  expect_refused(
      dir / "v.nhdr",
      "truncated data: expected 4000000000 bytes, but 0 compressed bytes in /dev/zero decompress to at most 0");
}

TEST(FuzzRegression, CompressedMetaImageWithoutDataLineEndIsRefused) {
  // "ElementDataFile = LOCAL" as the last bytes: no offset found, so no exact zlib count.
  test::TempDir dir;
  const std::string header =
      "ObjectType = Image\nNDims = 3\nDimSize = 2000 2000 1000\nElementType = MET_UCHAR\n"
      "CompressedData = True\nElementDataFile = LOCAL";
  test::write_file(dir / "v.mha", test::as_bytes(header));
  expect_refused(dir / "v.mha", "truncated data: " + kHugeDims + ", which zlib data of " +
                                    std::to_string(header.size()) + " bytes (the file) cannot hold");
}

// ITK's NIfTI reader aborted the process (an SVD of the orientation asserts finite input).
Bytes nifti_with_sform(const std::array<float, 12>& srow, const glm::dvec3& spacing = {1, 1, 1}) {
  Bytes h = test::nifti_header({2, 2, 2, 1}, 3, 2, 8, spacing);
  const std::int16_t sform_code = 1;
  std::memcpy(h.data() + 254, &sform_code, sizeof sform_code);
  std::memcpy(h.data() + 280, srow.data(), sizeof srow);
  return test::concat(h, Bytes(8));
}

TEST(FuzzRegression, NonFiniteSformIsRefusedBeforeItk) {
  test::TempDir dir;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  test::write_file(dir / "v.nii", nifti_with_sform({1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, nan}));
  expect_refused(dir / "v.nii", "NIfTI header: srow_z[3] is nan (must be finite)");
  test::write_file(dir / "v.nii.gz", test::gzip(nifti_with_sform({1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, nan})));
  expect_refused(dir / "v.nii.gz", "NIfTI header: srow_z[3] is nan (must be finite)");
}

TEST(FuzzRegression, NonFiniteSformIsRefusedWhateverSizeofHdrSays) {
  // nifti1_io takes the byte order from dim[0] and ignores a wrong sizeof_hdr; the check that
  // skipped such a header let ITK abort on the sform (fuzzer, CI seed 1).
  test::TempDir dir;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  Bytes h = nifti_with_sform({0, 0, 0, 0, -3.6e16f, nan, 1.2e-38f, 0, 0, 0, 0, 0});
  const std::int32_t sizeof_hdr = 1048924;
  std::memcpy(h.data(), &sizeof_hdr, sizeof sizeof_hdr);
  test::write_file(dir / "v.nii", h);
  expect_refused(dir / "v.nii", "NIfTI header: srow_y[1] is nan (must be finite)");
}

TEST(FuzzRegression, DegenerateSformIsRefusedBeforeItk) {
  test::TempDir dir;
  test::write_file(dir / "v.nii", nifti_with_sform({1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0}));
  expect_refused(dir / "v.nii", "NIfTI header: sform (sform_code 1) has a zero column 2");
}

TEST(FuzzRegression, ValidSformStillOpens) {
  test::TempDir dir;
  test::write_file(dir / "v.nii", nifti_with_sform({2, 0, 0, 5, 0, 2, 0, 6, 0, 0, 3, 7}, {2, 2, 3}));
  const auto source = open_volume(test::file_spec(dir / "v.nii"));
  EXPECT_EQ(source->info().spacing, glm::dvec3(2, 2, 3));
}

TEST(FuzzRegression, SmallTextNrrdsStillOpen) {
  test::TempDir dir;
  const std::string small = "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: ";
  test::write_file(dir / "a.nrrd", test::as_bytes(small + "ascii\n\n0 1 2 3 4 5 6 7\n"));
  test::write_file(dir / "h.nrrd", test::as_bytes(small + "hex\n\n0001020304050607\n"));
  for (const char* name : {"a.nrrd", "h.nrrd"}) {
    const auto source = open_volume(test::file_spec(dir / name));
    const Bytes voxels = test::read_all(*source);
    ASSERT_EQ(voxels.size(), 8u) << name;
    for (std::size_t i = 0; i < voxels.size(); ++i) EXPECT_EQ(std::to_integer<int>(voxels[i]), int(i)) << name;
  }
}

// The stored voxels are counted in the file's bitpix, not in the float32 ITK rescales them to:
// a scaled uint8 .nii.gz of the right size was refused as truncated before.
TEST(FuzzRegression, ScaledNiftisOfTheRightSizeStillOpen) {
  test::TempDir dir;
  Bytes h = test::nifti_header({2, 2, 2, 1}, 3, 2, 8, {1, 1, 1});
  const float slope = 2.0f;
  std::memcpy(h.data() + 112, &slope, sizeof slope);
  Bytes voxels(8);
  for (std::size_t i = 0; i < voxels.size(); ++i) voxels[i] = std::byte(i);
  test::write_file(dir / "v.nii", test::concat(h, voxels));
  test::write_file(dir / "v.nii.gz", test::gzip(test::concat(h, voxels)));
  for (const char* name : {"v.nii", "v.nii.gz"}) {
    const auto source = open_volume(test::file_spec(dir / name));
    EXPECT_EQ(source->info().type, VoxelType::Float32) << name;  // ITK rescales
    const Bytes all = test::read_all(*source);
    ASSERT_EQ(all.size(), 8u * 4u) << name;
    float last = 0;
    std::memcpy(&last, all.data() + 7 * 4, 4);
    EXPECT_EQ(last, 14.0f) << name;  // 7 * scl_slope
  }
}

}  // namespace
}  // namespace bc
