// A frame rendered in horizontal stripes (host/frame/stripes.h) equals the whole frame: every
// pixel's ray and the alpha in front of it are the same, only the rects are clipped.
#include <gtest/gtest.h>

#include <algorithm>

#include "agent/cpu/cpu_brick_renderer.h"
#include "agent/reference/reference_renderer.h"
#include "host/composite/cpu_compositor.h"
#include "host/frame/local_frame.h"
#include "host/frame/stripes.h"
#include "host/volume/brick_ranges.h"
#include "tests/render/test_scenes.h"

namespace bc {
namespace {

TEST(PlanStripes, CoverEveryRowOnceWithinTheBudget) {
  const int width = 300, height = 1001;
  const std::uint64_t budget = std::uint64_t(width) * kStripeBytesPerPixel * 64 + 5;  // 64 rows and a bit
  const std::vector<Stripe> stripes = plan_stripes(width, height, budget);
  int next = 0;
  for (const Stripe& s : stripes) {
    EXPECT_EQ(s.y0, next);
    EXPECT_GE(s.rows, 1);
    EXPECT_LE(std::uint64_t(s.rows) * width * kStripeBytesPerPixel, budget);
    next += s.rows;
  }
  EXPECT_EQ(next, height);
  EXPECT_EQ(stripes.size(), 16u);  // 15 of 64 rows and the last 41
}

TEST(PlanStripes, OneStripeWhenTheImageFitsAndOneRowWhenNothingDoes) {
  EXPECT_EQ(plan_stripes(512, 512, kDefaultImageBudgetBytes), (std::vector<Stripe>{{0, 512}}));
  EXPECT_EQ(plan_stripes(1024, 1024, kDefaultImageBudgetBytes).size(), 1u);  // normal frames: the unstriped path
  EXPECT_GT(plan_stripes(8192, 8192, kDefaultImageBudgetBytes).size(), 1u);
  EXPECT_EQ(plan_stripes(1, 1, 1), (std::vector<Stripe>{{0, 1}}));
  EXPECT_EQ(plan_stripes(4, 3, 1).size(), 3u);
}

TEST(ClipToStripe, KeepsColumnsAndCutsRows) {
  EXPECT_EQ(clip_to_stripe({5, 10, 20, 30}, {20, 5}), (TileRect{5, 20, 20, 5}));
  EXPECT_EQ(clip_to_stripe({5, 10, 20, 30}, {0, 12}), (TileRect{5, 10, 20, 2}));
  EXPECT_TRUE(clip_to_stripe({5, 10, 20, 30}, {40, 8}).empty());
  EXPECT_EQ(in_stripe({5, 20, 20, 5}, {20, 5}), (TileRect{5, 0, 20, 5}));
}

struct Striped {
  Image image;
  FrameStats stats;
};

// The frame stripe by stripe, the stripes stacked back into one image.
Striped render_striped(const FrameSetup& frame, const VolumeSource& volume, int rows,
                       std::span<const BrickValueRange> ranges = {}) {
  CpuBrickRenderer renderer(2);
  CpuCompositor compositor;
  Striped out{Image(frame.image.width, frame.image.height), {}};
  const auto stripes = plan_stripes(frame.image.width, frame.image.height,
                                    std::uint64_t(rows) * frame.image.width * kStripeBytesPerPixel);
  EXPECT_GT(stripes.size(), 2u);
  for (const Stripe& s : stripes) {
    const FrameOutput part = render_local_frame(frame, volume, renderer, compositor, nullptr, ranges, s);
    EXPECT_EQ(part.image.width, frame.image.width);
    EXPECT_EQ(part.image.height, s.rows);
    std::copy(part.image.rgba.begin(), part.image.rgba.end(), out.image.pixel(0, s.y0));
    out.stats.samples += part.stats.samples;
    out.stats.samples_skipped += part.stats.samples_skipped;
    out.stats.bricks_rendered += part.stats.bricks_rendered;
    out.stats.bricks_skipped_empty += part.stats.bricks_skipped_empty;
    out.stats.bricks_skipped_opaque += part.stats.bricks_skipped_opaque;
  }
  return out;
}

FrameOutput render_whole(const FrameSetup& frame, const VolumeSource& volume,
                         std::span<const BrickValueRange> ranges = {}) {
  CpuBrickRenderer renderer(2);
  CpuCompositor compositor;
  return render_local_frame(frame, volume, renderer, compositor, nullptr, ranges);
}

TEST(StripedFrame, EqualsTheWholeFrameExactlyWithoutTheOpaqueSkip) {
  const auto volume = test::smooth_volume({37, 53, 29}, VoxelType::UInt8);
  Scene scene = test::brick_perspective_scene(volume->info(), {-30, -45, 60}, 8);
  scene.image.width = 96;
  scene.image.height = 77;
  scene.render.tau = 0.95;  // alpha passing on: rays start from the stripe's accumulated alpha
  scene.render.skip_opaque = false;
  const FrameSetup frame(scene, volume->info(), volume->default_window());
  const FrameOutput whole = render_whole(frame, *volume);
  const Striped striped = render_striped(frame, *volume, 7);  // stripes cut through every footprint
  EXPECT_EQ(max_abs_difference(striped.image, whole.image), 0.0);
  EXPECT_EQ(striped.stats.samples, whole.stats.samples);
}

TEST(StripedFrame, WithSkippingStaysWithinTheEarlyTerminationBound) {
  // A stripe may skip a brick whose footprint is opaque in its rows only: a skipped ray would
  // have taken one sample at A >= tau, so the difference is at most 1 - tau (contract §4).
  const auto volume = test::smooth_volume({37, 53, 29}, VoxelType::UInt8);
  Scene scene = test::brick_perspective_scene(volume->info(), {-30, -45, 60}, 8);
  scene.image.width = 96;
  scene.image.height = 77;
  scene.render.tau = 0.9;
  const FrameSetup frame(scene, volume->info(), volume->default_window());
  const BrickGrid grid(volume->info().dims, scene.render.brick_size);
  const auto ranges = compute_brick_ranges(*volume, grid);
  const FrameOutput whole = render_whole(frame, *volume, ranges);
  const Striped striped = render_striped(frame, *volume, 5, ranges);
  // The test is about skipping: it must happen, in the stripes and (for the bound to be about
  // the stripes' own skips) more often than in the whole frame, and save samples.
  EXPECT_GT(whole.stats.bricks_skipped_opaque, 0);
  EXPECT_GT(striped.stats.bricks_skipped_opaque, whole.stats.bricks_skipped_opaque)
      << "a stripe sees footprints opaque in its rows only";
  Scene no_skip = scene;
  no_skip.render.skip_opaque = false;
  const FrameSetup frame_no_skip(no_skip, volume->info(), volume->default_window());
  const Striped unskipped = render_striped(frame_no_skip, *volume, 5, ranges);
  EXPECT_EQ(unskipped.stats.bricks_skipped_opaque, 0);
  EXPECT_LT(striped.stats.samples, unskipped.stats.samples) << "skipped bricks take no samples";
  EXPECT_LE(max_abs_difference(striped.image, whole.image), 1 - scene.render.tau);
}

TEST(OnePixelImage, TheBrickedFrameEqualsTheReference) {
  const auto volume = test::smooth_volume({37, 53, 29}, VoxelType::UInt16);
  for (const auto& scene : {test::brick_perspective_scene(volume->info(), {-30, -45, 60}, 8),
                            test::brick_orthographic_scene(volume->info(), {0.6, -0.5, -0.62}, 90, 16)}) {
    Scene s = scene;
    s.image.width = s.image.height = 1;
    s.render.tau = 1;
    const FrameSetup frame(s, volume->info(), volume->default_window());
    const FrameOutput out = render_whole(frame, *volume);
    const ReferenceResult ref = render_reference(frame, *volume);
    ASSERT_EQ(out.image.width, 1);
    ASSERT_EQ(out.image.height, 1);
    EXPECT_GT(out.image.rgba[3], 0.01f) << "the pixel's ray should meet the volume";
    EXPECT_EQ(out.stats.samples + out.stats.samples_skipped, ref.samples);
    EXPECT_LE(max_abs_difference(out.image, ref.image), 1e-5);
  }
}

}  // namespace
}  // namespace bc
