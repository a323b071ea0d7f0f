// Only what the scene requires (SPEC §7): bricks the transfer function makes transparent and
// bricks behind an opaque footprint are skipped, without changing the image beyond its bound.
#include <gtest/gtest.h>

#include <fstream>
#include <thread>

#include "agent/cpu/cpu_brick_renderer.h"
#include "host/composite/cpu_compositor.h"
#include "host/frame/local_frame.h"
#include "host/render/brick_visibility.h"
#include "host/volume/brick_ranges.h"
#include "host/volume/volume_source.h"
#include "host/volume/volume_spec.h"
#include "tests/render/test_scenes.h"

namespace bc {
namespace {

FrameOutput render(const Scene& scene, const VolumeSource& volume, std::span<const BrickValueRange> ranges) {
  const FrameSetup frame(scene, volume.info(), volume.default_window());
  CpuBrickRenderer renderer(2);
  CpuCompositor compositor;
  return render_local_frame(frame, volume, renderer, compositor, nullptr, ranges);
}

TEST(SkipEmpty, TransparentBricksAreSkippedAndTheImageIsUnchanged) {
  const auto volume = test::smooth_volume({41, 41, 41}, VoxelType::UInt8);
  Scene scene = test::perspective_scene(volume->info(), {-40, -50, 70});
  // Opacity only above s = 0.6: most bricks hold nothing visible.
  scene.transfer_function = TransferFunction({{0, 0, 0, 0, 0}, {0.6, 1, 0.5, 0.2, 0}, {1, 1, 1, 1, 0.8}});
  scene.render.brick_size = 8;
  const BrickGrid grid(volume->info().dims, 8);
  const auto ranges = compute_brick_ranges(*volume, grid);
  const FrameOutput all = render(scene, *volume, {});
  const FrameOutput skipped = render(scene, *volume, ranges);
  EXPECT_GT(skipped.stats.bricks_skipped_empty, 0);
  EXPECT_LT(skipped.stats.samples, all.stats.samples);
  EXPECT_EQ(max_abs_difference(skipped.image, all.image), 0.0);
  scene.render.skip_empty = false;
  EXPECT_EQ(render(scene, *volume, ranges).stats.bricks_skipped_empty, 0);
}

TEST(SkipEmpty, RangesCountInfinitiesAsTheWindowEnds) {
  const auto volume = test::smooth_volume({9, 9, 9}, VoxelType::Float32);
  Scene scene = test::perspective_scene(volume->info(), {-20, -20, 20});
  scene.transfer_function = TransferFunction({{0, 0, 0, 0, 0}, {0.99, 0, 0, 0, 0}, {1, 1, 1, 1, 1}});
  const FrameSetup frame(scene, volume->info(), {0, 10});
  EXPECT_TRUE(brick_is_empty({1, 2, false, false}, frame));
  EXPECT_FALSE(brick_is_empty({1, 2, true, false}, frame)) << "+Inf is hi: s = 1, opaque";
  EXPECT_TRUE(brick_is_empty({1, 2, false, true}, frame)) << "-Inf is lo: s = 0, transparent";
  EXPECT_TRUE(brick_is_empty({1, 0, false, false}, frame)) << "only NaN: transparent";
}

TEST(SkipOpaque, BricksBehindOpaqueFootprintsAreSkippedWithinTheTerminationBound) {
  const auto volume = test::smooth_volume({41, 41, 41}, VoxelType::UInt8);
  Scene scene = test::orthographic_scene(volume->info(), {0, 0, -1}, 60);
  scene.transfer_function = TransferFunction({{0, 1, 1, 1, 0.9}, {1, 1, 0, 0, 0.9}});
  scene.render.brick_size = 8;
  const FrameOutput exact = render(scene, *volume, {});
  scene.render.tau = 0.95;
  const FrameOutput cut = render(scene, *volume, {});
  EXPECT_GT(cut.stats.bricks_skipped_opaque, 0);
  EXPECT_LE(max_abs_difference(cut.image, exact.image), 1 - 0.95 + 1e-6);
  scene.render.skip_opaque = false;
  const FrameOutput rendered = render(scene, *volume, {});
  EXPECT_EQ(rendered.stats.bricks_skipped_opaque, 0);
  EXPECT_GT(rendered.stats.samples, cut.stats.samples);
}

TEST(PassAlpha, StartingRaysFromTheAlphaInFrontSavesSamplesWithinTheTerminationBound) {
  const auto volume = test::smooth_volume({41, 41, 41}, VoxelType::UInt8);
  Scene scene = test::orthographic_scene(volume->info(), {0.2, 0.3, -1}, 60);
  scene.transfer_function = TransferFunction({{0, 1, 1, 1, 0.3}, {1, 1, 0, 0, 0.5}});
  scene.render.brick_size = 8;
  scene.render.skip_opaque = false;
  const FrameOutput exact = render(scene, *volume, {});
  scene.render.tau = 0.95;
  const FrameOutput passed = render(scene, *volume, {});
  scene.render.pass_alpha = false;
  const FrameOutput own = render(scene, *volume, {});
  EXPECT_LT(passed.stats.samples, own.stats.samples);
  EXPECT_LE(max_abs_difference(passed.image, exact.image), 1 - 0.95 + 1e-6);
  EXPECT_LE(max_abs_difference(own.image, exact.image), 1 - 0.95 + 1e-6);
}

TEST(BrickRanges, AreCachedBesideTheFileAndRecomputedWhenItChanges) {
  const auto dir = std::filesystem::temp_directory_path() / "brickcast_ranges_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const auto raw = dir / "v.raw";
  auto write = [&](std::uint8_t value) {
    std::vector<std::uint8_t> v(9 * 9 * 9, value);
    std::ofstream(raw, std::ios::binary).write(reinterpret_cast<const char*>(v.data()), std::streamsize(v.size()));
  };
  write(7);
  VolumeSpec spec;
  spec.kind = VolumeSpec::Kind::Raw;
  spec.path = raw;
  spec.dims = {9, 9, 9};
  spec.type = VoxelType::UInt8;
  const BrickGrid grid({9, 9, 9}, 4);
  {
    const auto volume = open_volume(spec);
    const auto r = brick_ranges(spec, *volume, grid);
    ASSERT_EQ(r.size(), 8u);
    EXPECT_EQ(r[0].lo, 7);
    EXPECT_EQ(r[7].hi, 7);
  }
  EXPECT_TRUE(std::filesystem::exists(dir / "v.raw.brickcast-ranges-b4.json"));
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  write(9);
  const auto volume = open_volume(spec);
  EXPECT_EQ(brick_ranges(spec, *volume, grid)[3].hi, 9) << "a changed file must not reuse the old ranges";
}

}  // namespace
}  // namespace bc
