#pragma once
// DICOM CT slices written tag by tag with GDCM's plain Writer (the DICOM tests and the command
// line test that renders a series folder): the reader under test sees exactly these values.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace bc::test {

struct SliceWrite {
  std::uint16_t columns = 6, rows = 5;
  int pixel_columns = -1;  // columns of pixel data actually written (-1: `columns`)
  bool is_signed = false;
  unsigned short bits_stored = 12;
  double slope = 1.0, intercept = -1024.0;
  double row_spacing = 0.5, column_spacing = 0.75;
  std::string series = "1.2.826.0.1.3680043.2.1125.1.1";
};

// The stored value of point (x, y) of slice k: distinct, within 12 bits.
std::uint16_t stored(const SliceWrite& w, std::int64_t x, std::int64_t y, std::int64_t k);

// Slice k at position z (gdcm::Writer fills the file meta from the data set).
void write_slice(const std::filesystem::path& path, const SliceWrite& w, int k, double z);

// Slices k = 0 .. n-1 at z = 100 + 2.5 k, written under names that do not sort by position.
void write_series(const std::filesystem::path& dir, const SliceWrite& w, int n, int skip = -1);

// A DICOMDIR at `path` written by hand (the PS3.10 media directory: a directory record sequence),
// with one IMAGE record per entry of `references`, each a ReferencedFileID value as given
// ("SE1\\IM0": components separated by backslashes, relative to the DICOMDIR's folder).
void write_dicomdir(const std::filesystem::path& path, const std::vector<std::string>& references);

}  // namespace bc::test
