// The row-by-row PNG writer: the same file as write_png however the rows are split, and nothing
// under the target name until the last row is in.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>

#include "host/error.h"
#include "host/image_io/image_writers.h"
#include "host/image_io/png_stream_writer.h"
#include "tests/frame/png_decode.h"

namespace bc {
namespace {

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

Image gradient(int w, int h) {
  Image im(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float* p = im.pixel(x, y);
      p[3] = float(x) / float(w);
      p[0] = p[3] * float(y) / float(h);
      p[1] = p[3] * 0.5f;
      p[2] = 0.1f * p[3];
    }
  return im;
}

Image rows_of(const Image& im, int y0, int n) {
  Image r(im.width, n);
  std::copy(im.pixel(0, y0), im.pixel(0, y0) + std::size_t(im.width) * n * 4, r.rgba.begin());
  return r;
}

TEST(PngStreamWriter, RowsInUnevenPiecesGiveTheSameFileAsTheWholeImage) {
  const auto dir = std::filesystem::temp_directory_path() / "brickcast_png_stream_test";
  std::filesystem::create_directories(dir);
  const Image im = gradient(37, 29);
  write_png(dir / "whole.png", im, {0.2, 0.3, 0.4}, true);
  PngStreamWriter png(dir / "rows.png", 37, 29, {0.2, 0.3, 0.4}, true);
  for (int y = 0, n = 1; y < 29; y += n, n += 2) {  // 1, 3, 5, ... rows, the last piece cut short
    n = std::min(n, 29 - y);
    png.write_rows(rows_of(im, y, n));
  }
  EXPECT_EQ(png.rows_written(), 29);
  png.finish();
  // Equal bytes mean nothing if both files are empty or broken: each must decode to the image.
  for (const char* name : {"rows.png", "whole.png"}) {
    const auto decoded = test::decode_png(dir / name);
    ASSERT_TRUE(decoded.has_value()) << name << " is missing, empty or not a PNG";
    EXPECT_EQ(decoded->width, 37u) << name;
    EXPECT_EQ(decoded->height, 29u) << name;
    // Every pixel is the image over the background, sRGB-encoded (IEC 61966-2-1), in 8 bits.
    int wrong = 0;
    for (int y = 0; y < 29; ++y)
      for (int x = 0; x < 37; ++x)
        for (int c = 0; c < 3; ++c) {
          const float* p = im.pixel(x, y);
          const double bg[3] = {0.2, 0.3, 0.4};
          const double linear = std::clamp(p[c] + (1.0 - p[3]) * bg[c], 0.0, 1.0);
          const double encoded = linear <= 0.0031308 ? 12.92 * linear : 1.055 * std::pow(linear, 1 / 2.4) - 0.055;
          const int want = int(std::floor(encoded * 255.0 + 0.5));
          if (std::abs(int(decoded->rgb[(std::size_t(y) * 37 + x) * 3 + c]) - want) > 0) ++wrong;
        }
    EXPECT_EQ(wrong, 0) << name << ": pixels differ from the image over its background";
  }
  EXPECT_TRUE(slurp(dir / "rows.png") == slurp(dir / "whole.png"));
  std::filesystem::remove_all(dir);
}

TEST(PngStreamWriter, AnUnfinishedImageLeavesNoFileAndTooManyRowsAreRefused) {
  const auto dir = std::filesystem::temp_directory_path() / "brickcast_png_stream_test2";
  std::filesystem::create_directories(dir);
  {
    PngStreamWriter png(dir / "half.png", 8, 6, {0, 0, 0}, false);
    png.write_rows(gradient(8, 3));
    EXPECT_THROW(png.finish(), Error);
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "half.png"));
  EXPECT_TRUE(std::filesystem::is_empty(dir)) << "the partial file is removed";
  {
    PngStreamWriter png(dir / "over.png", 8, 6, {0, 0, 0}, false);
    png.write_rows(gradient(8, 4));
    EXPECT_THROW(png.write_rows(gradient(8, 4)), Error);
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "over.png"));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace bc
