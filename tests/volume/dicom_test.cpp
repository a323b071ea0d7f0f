// DICOM series: CT slices written here tag by tag with GDCM's plain Writer (position,
// orientation, pixel spacing, rescale), under file names that do not sort by position, read
// back through open_volume.
#include <gtest/gtest.h>

#include <cstring>
#include <sstream>
#include <vector>

#include "dicom_writer.h"
#include "host/volume/volume_source.h"
#include "host/volume/volume_spec.h"
#include "test_files.h"

namespace bc {
namespace {

using test::Bytes;
using test::SliceWrite;
using test::stored;
using test::write_series;
using test::write_slice;
namespace fs = std::filesystem;

VolumeSpec dicom_spec(const fs::path& dir, const std::string& series = "") {
  VolumeSpec s;
  s.kind = VolumeSpec::Kind::Dicom;
  s.path = dir;
  s.series = series;
  return s;
}

std::string dicom_error(const VolumeSpec& spec) {
  return test::error_of([&] { open_volume(spec); });
}

TEST(Dicom, ACtSeriesIsOrderedByPositionWithRescaleAppliedAsInt16) {
  test::TempDir dir;
  SliceWrite w;
  write_series(dir / "ct", w, 4);
  const auto v = open_volume(dicom_spec(dir / "ct"));
  const VolumeInfo& info = v->info();
  EXPECT_EQ(info.dims, (Index3{6, 5, 4}));
  EXPECT_EQ(info.type, VoxelType::Int16);  // slope 1, intercept -1024, 12 bits stored: HU fit int16
  EXPECT_NEAR(info.spacing.x, 0.75, 1e-9);
  EXPECT_NEAR(info.spacing.y, 0.5, 1e-9);
  EXPECT_NEAR(info.spacing.z, 2.5, 1e-9);  // from the positions
  EXPECT_NEAR(info.origin.x, -10.0, 1e-9);
  EXPECT_NEAR(info.origin.z, 100.0, 1e-9);
  const Bytes got = test::read_all(*v);
  for (std::int64_t k = 0; k < 4; ++k)
    for (std::int64_t y = 0; y < 5; ++y)
      for (std::int64_t x = 0; x < 6; ++x) {
        std::int16_t value;
        std::memcpy(&value, got.data() + 2 * std::size_t((k * 5 + y) * 6 + x), 2);
        ASSERT_EQ(value, int(stored(w, x, y, k)) - 1024) << x << " " << y << " " << k;
      }
}

TEST(Dicom, NoRescaleKeepsTheStoredTypeAndAFractionalSlopeGivesFloat32) {
  test::TempDir dir;
  SliceWrite plain;
  plain.intercept = 0.0;
  write_series(dir / "plain", plain, 3);
  const auto p = open_volume(dicom_spec(dir / "plain"));
  EXPECT_EQ(p->info().type, VoxelType::UInt16);
  std::uint16_t first;
  std::memcpy(&first, test::read_box(*p, GridBox{{1, 0, 2}, {2, 1, 3}}).data(), 2);
  EXPECT_EQ(first, stored(plain, 1, 0, 2));

  SliceWrite scaled;
  scaled.slope = 0.5;
  scaled.intercept = 3.0;
  write_series(dir / "scaled", scaled, 3);
  const auto s = open_volume(dicom_spec(dir / "scaled"));
  EXPECT_EQ(s->info().type, VoxelType::Float32);
  float value;
  std::memcpy(&value, test::read_box(*s, GridBox{{1, 0, 2}, {2, 1, 3}}).data(), 4);
  EXPECT_EQ(value, 0.5f * float(stored(scaled, 1, 0, 2)) + 3.0f);
}

TEST(Dicom, AMissingSliceIsRefusedNamingTheGap) {
  test::TempDir dir;
  write_series(dir / "gap", SliceWrite{}, 6, 3);
  const std::string e = dicom_error(dicom_spec(dir / "gap"));
  EXPECT_EQ(
      e.rfind("dicom " + (dir / "gap").string() + ": series 1.2.826.0.1.3680043.2.1125.1.1: uneven slice positions: ",
              0),
      0u)
      << e;
  EXPECT_NE(e.find("(a missing slice?)"), std::string::npos) << e;
}

TEST(Dicom, ADoubledSliceIsRefused) {
  test::TempDir dir;
  const SliceWrite w;
  write_series(dir / "dup", w, 3);
  write_slice(dir / "dup" / "again", w, 1, 100 + 2.5);
  const std::string e = dicom_error(dicom_spec(dir / "dup"));
  EXPECT_NE(e.find("lie at the same position (a duplicate slice?)"), std::string::npos) << e;
}

TEST(Dicom, PixelDataShorterThanItsHeaderClaimsIsRefusedNamingTheFile) {
  test::TempDir dir;
  fs::create_directories(dir / "short");
  // Each header claims 6000 columns; the pixel data holds 6.
  SliceWrite wide;
  wide.columns = 6000;
  wide.pixel_columns = 6;
  for (int k = 0; k < 3; ++k) write_slice(dir / "short" / ("IM" + std::to_string(k) + "_0"), wide, k, 100 + 2.5 * k);
  const std::string e = dicom_error(dicom_spec(dir / "short"));
  const fs::path first = dir / "short" / "IM0_0";
  EXPECT_EQ(e, "file " + first.string() + ": pixel data of 60 bytes, its header's 6000x5 slice needs 60000") << e;
}

TEST(Dicom, TwoSeriesInOneFolderAreListedAndOneIsPickedBySeries) {
  test::TempDir dir;
  SliceWrite a, b;
  b.series = "1.2.826.0.1.3680043.2.1125.1.2";
  b.columns = 4;
  write_series(dir / "two", a, 3);
  fs::create_directories(dir / "more");
  write_series(dir / "more", b, 2);
  for (const auto& e : fs::directory_iterator(dir / "more"))
    fs::rename(e.path(), dir / "two" / ("B" + e.path().filename().string()));
  const std::string e = dicom_error(dicom_spec(dir / "two"));
  EXPECT_EQ(
      e, "dicom " + (dir / "two").string() +
             ": 2 series in one folder: 1.2.826.0.1.3680043.2.1125.1.1 (3 slices), 1.2.826.0.1.3680043.2.1125.1.2 (2 "
             "slices); pick one with \"series\"");
  EXPECT_EQ(read_volume_info(dicom_spec(dir / "two", b.series)).dims, (Index3{4, 5, 2}));
  EXPECT_EQ(read_volume_info(dicom_spec(dir / "two", a.series)).dims, (Index3{6, 5, 3}));
  EXPECT_NE(dicom_error(dicom_spec(dir / "two", "9.9")).find("no series 9.9 (the folder has "), std::string::npos);
}

// A disc's layout: DICOMDIR at the top, the images in subfolders it lists.
TEST(Dicom, ADicomdirOrItsFolderReadsTheSeriesItListsInSubfolders) {
  test::TempDir dir;
  const SliceWrite w;
  write_series(dir / "plain", w, 4);
  write_series(dir / "cd" / "DICOM" / "SE1", w, 4);
  std::vector<std::string> references;
  for (const auto& e : fs::directory_iterator(dir / "cd" / "DICOM" / "SE1"))
    references.push_back("DICOM\\SE1\\" + e.path().filename().string());
  test::write_dicomdir(dir / "cd" / "DICOMDIR", references);
  const auto plain = open_volume(dicom_spec(dir / "plain"));
  for (const fs::path& p : {dir / "cd" / "DICOMDIR", dir / "cd"}) {
    const auto listed = open_volume(dicom_spec(p));
    EXPECT_EQ(listed->info().dims, (Index3{6, 5, 4})) << p;
    EXPECT_EQ(listed->info().spacing, plain->info().spacing) << p;
    const GridBox all{{0, 0, 0}, listed->info().dims};
    EXPECT_EQ(test::read_box(*listed, all), test::read_box(*plain, all)) << p;
  }
}

TEST(Dicom, ADicomdirReferenceLeavingItsFolderOrMissingIsRefusedNamingIt) {
  test::TempDir dir;
  write_series(dir / "cd" / "SE1", SliceWrite{}, 3);
  write_series(dir / "outside", SliceWrite{}, 3);
  const std::string image = fs::directory_iterator(dir / "outside")->path().filename().string();
  const std::string label = "DICOMDIR " + (dir / "cd" / "DICOMDIR").string() + ": ";
  test::write_dicomdir(dir / "cd" / "DICOMDIR", {"..\\outside\\" + image});
  EXPECT_EQ(dicom_error(dicom_spec(dir / "cd" / "DICOMDIR")),
            label + "ReferencedFileID \"..\\outside\\" + image + "\" would leave the DICOMDIR's folder");
  test::write_dicomdir(dir / "cd" / "DICOMDIR", {"SE1\\NOSUCH"});
  EXPECT_EQ(dicom_error(dicom_spec(dir / "cd" / "DICOMDIR")),
            label + "lists " + (dir / "cd" / "SE1" / "NOSUCH").string() +
                " (ReferencedFileID \"SE1\\NOSUCH\"), which is missing");
  test::write_dicomdir(dir / "cd" / "DICOMDIR", {});
  EXPECT_EQ(dicom_error(dicom_spec(dir / "cd")), label + "lists no IMAGE record");
  test::write_file(dir / "cd" / "DICOMDIR", test::as_bytes("not dicom at all"));
  EXPECT_EQ(dicom_error(dicom_spec(dir / "cd" / "DICOMDIR")), label + "not a DICOM file GDCM can read");
}

TEST(Dicom, SlicesOfDifferentSizesOrNoImagesAreRefused) {
  test::TempDir dir;
  SliceWrite w;
  write_series(dir / "mixed", w, 3);
  SliceWrite wide = w;
  wide.columns = 8;
  write_slice(dir / "mixed" / "wide", wide, 3, 100 + 2.5 * 3);
  const std::string e = dicom_error(dicom_spec(dir / "mixed"));
  EXPECT_EQ(e.rfind("file " + (dir / "mixed" / "wide").string() + ": is 8x5, the series' first slice 6x5", 0), 0u) << e;
  fs::create_directories(dir / "none");
  test::write_file(dir / "none" / "readme.txt", test::as_bytes("hello"));
  EXPECT_EQ(dicom_error(dicom_spec(dir / "none")),
            "dicom " + (dir / "none").string() + ": no DICOM image in the folder (1 files)");
}

}  // namespace
}  // namespace bc
