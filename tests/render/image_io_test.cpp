// Image files: EXR holds the premultiplied float image exactly; PNG the composited 8-bit one.
#include <gtest/gtest.h>

#include <fstream>

#include <spng.h>

#include "host/error.h"
#include "host/image_io/image_writers.h"

namespace bc {
namespace {

std::filesystem::path temp_dir() {
  const auto d = std::filesystem::temp_directory_path() / "brickcast_image_io_test";
  std::filesystem::create_directories(d);
  return d;
}

Image gradient(int w, int h) {
  Image im(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float* p = im.pixel(x, y);
      p[3] = float(x) / (w - 1);
      p[0] = p[3] * float(y) / (h - 1);
      p[1] = p[3] * 0.25f;
      p[2] = 0;
    }
  return im;
}

TEST(ExrFile, RoundTripsThePremultipliedFloatImageWithRowZeroFirst) {
  const Image im = gradient(13, 7);
  const auto f = temp_dir() / "a.exr";
  write_exr(f, im);
  const Image back = read_exr(f);
  ASSERT_EQ(back.width, 13);
  ASSERT_EQ(back.height, 7);
  EXPECT_EQ(max_abs_difference(im, back), 0.0);
  EXPECT_FALSE(std::filesystem::exists(temp_dir() / ".a.exr.partial"));
}

TEST(PngFile, HoldsTheImageOverTheBackground) {
  const Image im = gradient(5, 3);
  const auto f = temp_dir() / "a.png";
  write_png(f, im, {0, 0, 1});
  std::ifstream in(f, std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), {});
  spng_ctx* ctx = spng_ctx_new(0);
  spng_set_png_buffer(ctx, bytes.data(), bytes.size());
  std::vector<unsigned char> rgb(5 * 3 * 3);
  ASSERT_EQ(spng_decode_image(ctx, rgb.data(), rgb.size(), SPNG_FMT_RGB8, 0), 0);
  spng_ctx_free(ctx);
  // Pixel (0, 0): alpha 0, so the blue background; pixel (4, 2): alpha 1, red 1.
  EXPECT_EQ(rgb[2], 255);
  EXPECT_EQ(rgb[0], 0);
  const std::size_t last = (2 * 5 + 4) * 3;
  EXPECT_EQ(rgb[last + 0], 255);
  EXPECT_EQ(rgb[last + 1], 64);
  EXPECT_EQ(rgb[last + 2], 0);
}

TEST(ImageFiles, AnUnwritablePathIsAnErrorAndLeavesNothing) {
  const Image im = gradient(4, 4);
  EXPECT_THROW(write_png("/nonexistent-dir/x.png", im, {0, 0, 0}), Error);
  EXPECT_THROW(write_exr("/nonexistent-dir/x.exr", im), Error);
  EXPECT_FALSE(std::filesystem::exists("/nonexistent-dir"));
}

}  // namespace
}  // namespace bc
