// The tile format (contract §5): encodings round-trip within their precision, and footprints hold
// every pixel whose ray meets the brick.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>

#include "host/composite/cpu_compositor.h"
#include "host/render/grid_ray.h"
#include "host/render/tile.h"
#include "host/render/tile_footprint.h"
#include "tests/render/test_scenes.h"

namespace bc {
namespace {

TEST(TileEncoding, EachFormatRoundTripsWithinItsPrecision) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0, 1);
  const TileRect rect{3, 4, 17, 9};
  std::vector<float> rgba(rect.pixel_count() * 4);
  for (float& v : rgba) v = u(rng);
  // Values near 0 too, where half floats are subnormal.
  for (std::size_t i = 0; i < 64; ++i) rgba[i] = std::ldexp(u(rng), -int(i % 24));
  // Bounds: round to nearest is off by at most half a step. Half floats (11 significant bits):
  // a value in [2^e, 2^(e+1)) is off by at most 2^(e-11) <= |v| * 2^-11, and below 2^-14, the
  // subnormal step 2^-24, by 2^-25. RGBA8 steps are 1/255.
  auto half_bound = [](double v) { return std::max(std::abs(v) * 0x1p-11, 0x1p-25); };
  const std::pair<TileFormat, std::function<double(double)>> formats[] = {
      {TileFormat::RGBA32F, [](double) { return 0.0; }},
      {TileFormat::RGBA16F, half_bound},
      {TileFormat::RGBA8, [](double) { return 0.5 / 255 + 1e-7; }}};
  for (const auto& [format, bound] : formats) {
    const Tile t = Tile::encode(rect, format, rgba);
    EXPECT_EQ(t.pixels.size(), std::size_t(rect.pixel_count()) * bytes_per_pixel(format));
    double worst = 0, worst_over_bound = 0;
    for (std::int64_t i = 0; i < rect.pixel_count(); ++i) {
      const auto p = t.pixel(i);
      for (int c = 0; c < 4; ++c) {
        const double v = rgba[4 * i + c], e = std::abs(double(p[c]) - v);
        worst = std::max(worst, e);
        if (e > bound(v)) worst_over_bound = std::max(worst_over_bound, e / bound(v));
      }
    }
    EXPECT_EQ(worst_over_bound, 0.0) << to_string(format) << ": an error past half a step (ratio shown)";
    if (format == TileFormat::RGBA16F) {
      EXPECT_LE(worst, 1.0 / 4096) << "values in [0, 1]: half of 2^-11";
    }
  }
}

TEST(CpuCompositor, CompositesUnderTheAccumulatedImage) {
  CpuCompositor c;
  c.begin(4, 3);
  const TileRect r{1, 1, 2, 1};
  c.composite(Tile::encode(r, TileFormat::RGBA32F, std::vector<float>{0.5f, 0, 0, 0.5f, 0, 0, 0, 0}));
  c.composite(Tile::encode(r, TileFormat::RGBA32F, std::vector<float>{0, 0.4f, 0, 0.8f, 0, 0.25f, 0, 0.25f}));
  std::vector<float> alpha(2);
  c.read_alpha(r, alpha);
  EXPECT_FLOAT_EQ(alpha[0], 0.5f + 0.5f * 0.8f);
  EXPECT_FLOAT_EQ(alpha[1], 0.25f);
  const Image im = c.finish();
  EXPECT_FLOAT_EQ(im.pixel(1, 1)[1], 0.5f * 0.4f);
  EXPECT_FLOAT_EQ(im.pixel(0, 0)[3], 0.0f);
  CpuCompositor d;
  d.begin(2, 2);
  EXPECT_THROW(d.composite(Tile::encode({1, 1, 2, 1}, TileFormat::RGBA32F, std::vector<float>(8))),
               std::invalid_argument);
}

// Every pixel outside a brick's footprint has a ray that owns no sample of the brick.
TEST(TileFootprint, HoldsEveryPixelWhoseRayMeetsTheBrick) {
  const auto volume = test::smooth_volume({30, 25, 20}, VoxelType::UInt8);
  const VolumeInfo& info = volume->info();
  const std::vector<Scene> scenes = {test::perspective_scene(info, {-20, 50, 35}, 48, 40),
                                     test::orthographic_scene(info, {0.3, -0.8, 0.5}, 40, 48, 40),
                                     test::perspective_scene(info, {12, 13, 9}, 48, 40)};
  for (const Scene& scene : scenes) {
    const FrameSetup frame(scene, info, volume->default_window());
    const BrickGrid grid(info.dims, 8);
    for (std::int64_t id = 0; id < grid.brick_count(); ++id) {
      const Index3 b = grid.index(id);
      const TileRect r = tile_footprint(frame, grid, b);
      const OwnedBox box = owned_box(grid, b);
      for (int y = 0; y < scene.image.height; ++y)
        for (int x = 0; x < scene.image.width; ++x) {
          if (x >= r.x && x < r.x + r.width && y >= r.y && y < r.y + r.height) continue;
          const GridRay ray = to_grid(frame.rays.ray(x, y), info);
          const auto run = owned_samples(ray, box, frame.dt);
          ASSERT_LT(run.last, run.first) << "brick " << id << " pixel " << x << "," << y;
        }
    }
  }
}

}  // namespace
}  // namespace bc

namespace bc {
namespace {

TEST(TileCrop, ATransparentBorderIsCroppedAndTheVisiblePixelsKept) {
  for (TileFormat f : {TileFormat::RGBA32F, TileFormat::RGBA16F, TileFormat::RGBA8}) {
    const TileRect rect{10, 20, 6, 5};
    std::vector<float> rgba(std::size_t(rect.pixel_count()) * 4, 0.0f);
    auto at = [&](int x, int y) { return &rgba[(std::size_t(y) * rect.width + x) * 4]; };
    at(2, 1)[3] = 0.5f;
    at(4, 3)[0] = 0.25f;
    const Tile full = Tile::encode(rect, f, rgba);
    const Tile cropped = crop_to_visible(full);
    EXPECT_EQ(cropped.rect, (TileRect{12, 21, 3, 3})) << to_string(f);
    EXPECT_EQ(cropped.pixels.size(), std::size_t(9) * bytes_per_pixel(f));
    EXPECT_TRUE(rect_within(cropped.rect, rect));
    for (int y = 0; y < 3; ++y)
      for (int x = 0; x < 3; ++x)
        EXPECT_EQ(cropped.pixel(y * 3 + x), full.pixel((y + 1) * rect.width + x + 2)) << to_string(f);
  }
}

TEST(TileCrop, AnAllTransparentTileKeepsOnePixelAndAFullOneIsUntouched) {
  const TileRect rect{3, 4, 7, 2};
  const Tile empty = crop_to_visible(Tile::encode(rect, TileFormat::RGBA32F, std::vector<float>(14 * 4, 0.0f)));
  EXPECT_EQ(empty.rect, (TileRect{3, 4, 1, 1}));
  EXPECT_EQ(empty.pixel(0), (std::array<float, 4>{0, 0, 0, 0}));
  const Tile full = Tile::encode(rect, TileFormat::RGBA32F, std::vector<float>(14 * 4, 0.1f));
  EXPECT_EQ(crop_to_visible(full).rect, rect);
  EXPECT_FALSE(rect_within({3, 4, 8, 2}, rect));
  EXPECT_FALSE(rect_within({3, 4, 0, 2}, rect));
}

}  // namespace
}  // namespace bc
