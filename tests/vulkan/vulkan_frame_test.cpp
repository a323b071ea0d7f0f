// The whole-frame path (host/vulkan/vulkan_frame.h: Vulkan renderer and compositor on one
// context, one submission) renders the frame of the per-brick path (Vulkan renderer, CPU
// compositor): the same samples and images equal to 1e-6 with tau = 1, for several brick sizes
// and every tile format; with tau < 1 it skips no opaque footprints, so its image stays within
// 1 - tau of the per-brick one.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "agent/vulkan/vulkan_brick_renderer.h"
#include "host/composite/cpu_compositor.h"
#include "host/frame/local_frame.h"
#include "host/vulkan/vulkan_compositor.h"
#include "tests/render/test_scenes.h"
#include "tests/vulkan/vulkan_test_device.h"

namespace bc {
namespace {

struct Frames {
  FrameOutput per_brick, whole_frame;
};

Frames render_both(const Scene& scene, const VolumeSource& volume) {
  const FrameSetup frame(scene, volume.info(), volume.default_window());
  const auto renderer = make_vulkan_brick_renderer(test::vulkan_context());
  CpuCompositor cpu_compositor;
  const auto vulkan_compositor = make_vulkan_compositor(test::vulkan_context());
  Frames f;
  f.per_brick = render_local_frame(frame, volume, *renderer, cpu_compositor);
  f.whole_frame = render_local_frame(frame, volume, *renderer, *vulkan_compositor);
  return f;
}

// How far the two images differ beyond what skipping allows, per pixel (0 when within it).
// Both paths take the same samples until a ray's alpha A_s reaches tau (contract §4); only then may
// the per-brick path skip a brick (its whole footprint at A >= tau) that the whole-frame path
// renders, each such ray ending at its first sample. So C = C_s + (1 - A_s) R and
// A = A_s + (1 - A_s) R_a in both, the tails R (premultiplied, colour <= alpha: straight colours
// are at most 1) differing: |C_whole - C_brick| <= max(A_whole, A_brick) - A_s
// <= max(A_whole, A_brick) - tau, and the images are equal where neither alpha reaches tau.
// With this scene's opacities that is far below the contract's global 1 - tau (0.5 at tau 0.5).
double worst_past_skip_bound(const Image& a, const Image& b, double tau) {
  double worst = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) {
      const float *p = a.pixel(x, y), *q = b.pixel(x, y);
      const double bound = std::max(0.0, std::max(double(p[3]), double(q[3])) - tau);
      for (int c = 0; c < 4; ++c) worst = std::max(worst, std::abs(double(p[c]) - double(q[c])) - bound);
    }
  return worst;
}

TEST(VulkanFrame, WholeFrameEqualsPerBrickWithoutTermination) {
  const auto volume = test::smooth_volume({29, 23, 19}, VoxelType::UInt16);
  for (const std::int64_t brick_size : {4, 8, 13, 16}) {
    for (const TileFormat format : {TileFormat::RGBA32F, TileFormat::RGBA16F, TileFormat::RGBA8}) {
      SCOPED_TRACE("brick_size " + std::to_string(brick_size) + ", format " + std::to_string(int(format)));
      Scene scene = test::brick_perspective_scene(volume->info(), {-25, -40, 45}, brick_size);
      scene.render.tau = 1;
      scene.render.tile_format = format;
      const Frames f = render_both(scene, *volume);
      EXPECT_GT(f.per_brick.stats.bricks_rendered, 1);
      EXPECT_EQ(f.whole_frame.stats.bricks_rendered, f.per_brick.stats.bricks_rendered);
      EXPECT_EQ(f.whole_frame.stats.tile_bytes, f.per_brick.stats.tile_bytes);
      EXPECT_GT(f.per_brick.stats.samples, 0u);
      EXPECT_EQ(f.whole_frame.stats.samples, f.per_brick.stats.samples);
      EXPECT_LE(max_abs_difference(f.per_brick.image, f.whole_frame.image), 1e-6);
    }
  }
}

TEST(VulkanFrame, WholeFrameWithTerminationStaysWithinTheBound) {
  const auto volume = test::smooth_volume({29, 23, 19}, VoxelType::UInt16);
  for (const double tau : {0.9, 0.5}) {
    for (const bool skip_opaque : {true, false}) {
      SCOPED_TRACE("tau " + std::to_string(tau) + (skip_opaque ? ", skip_opaque" : ""));
      Scene scene = test::brick_perspective_scene(volume->info(), {-25, -40, 45}, 8);
      scene.render.tau = tau;
      scene.render.skip_opaque = skip_opaque;
      const Frames f = render_both(scene, *volume);
      EXPECT_EQ(f.whole_frame.stats.bricks_skipped_opaque, 0);
      if (skip_opaque) {
        EXPECT_GT(f.per_brick.stats.bricks_skipped_opaque, 0) << "the bound below is about skipped bricks";
      }
      EXPECT_LE(max_abs_difference(f.per_brick.image, f.whole_frame.image), 1 - tau);
      EXPECT_LE(worst_past_skip_bound(f.per_brick.image, f.whole_frame.image, tau), 1e-6);
      // Without the skip both paths take the same samples, from the same alpha in front.
      if (!skip_opaque) {
        EXPECT_EQ(f.whole_frame.stats.samples, f.per_brick.stats.samples);
        EXPECT_LE(max_abs_difference(f.per_brick.image, f.whole_frame.image), 1e-6);
      }
    }
  }
}

}  // namespace
}  // namespace bc
