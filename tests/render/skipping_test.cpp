// Only what the scene requires (contract §7): bricks the transfer function makes transparent and
// bricks behind an opaque footprint are skipped, without changing the image beyond its bound.
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <thread>

#include "agent/cpu/cpu_brick_renderer.h"
#include "host/composite/cpu_compositor.h"
#include "host/frame/local_frame.h"
#include "host/render/brick_visibility.h"
#include "host/render/tile_footprint.h"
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
  // Bricks alone: macrocells (contract §7.3) would skip the same empty samples inside them.
  scene.render.skip_macrocells = false;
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

TEST(SkipEmpty, WithPreintegrationABrickNextToAnOpaqueNeighbourIsNotEmpty) {
  // x <= 8: 0 (transparent), x >= 9: 255 (opaque). Brick 0 on x (points 0..8) is empty for
  // point sampling; pre-integrated, a ray running in -x takes segments from s = 1 at p_{k-1}
  // in brick 1 to s = 0 at p_k in brick 0 (contract §11), which have opacity.
  VolumeInfo info;
  info.dims = {33, 17, 17};
  info.type = VoxelType::UInt8;
  std::vector<std::byte> bytes(std::size_t(info.point_count()));
  for (std::size_t n = 0; n < bytes.size(); ++n) bytes[n] = std::byte(n % 33 >= 9 ? 255 : 0);
  MemoryVolumeSource volume(info, std::move(bytes), "step edge");
  Scene scene = test::orthographic_scene(info, {-1, 0.1, 0.05}, 24);
  scene.window = std::array<double, 2>{0, 255};
  scene.transfer_function =
      TransferFunction({{0, 0, 0, 0, 0}, {0.4, 1, 0, 0, 0}, {0.5, 0, 1, 0, 0.9}, {0.6, 0, 0, 1, 0}});
  scene.render.brick_size = 8;
  scene.render.step = 2;
  const BrickGrid grid(info.dims, 8);
  const auto ranges = compute_brick_ranges(volume, grid);
  const FrameSetup point(scene, info, volume.default_window());
  EXPECT_TRUE(brick_is_empty(ranges, grid, {0, 1, 1}, point)) << "point sampling: nothing to see in brick 0";
  scene.render.preintegrated = true;
  const FrameSetup preint(scene, info, volume.default_window());
  EXPECT_FALSE(brick_is_empty(ranges, grid, {0, 1, 1}, preint));
  const FrameOutput all = render(scene, volume, {});
  const FrameOutput skipped = render(scene, volume, ranges);
  EXPECT_EQ(max_abs_difference(skipped.image, all.image), 0.0);
  // The rule per brick alone would skip it, yet its tile is not transparent.
  EXPECT_TRUE(brick_is_empty(ranges[std::size_t(grid.id({0, 1, 1}))], preint));
  CpuBrickRenderer renderer(1);
  renderer.begin_frame(preint, grid);
  const BrickData data = load_brick(volume, grid, {0, 1, 1}, preint.ghost);
  const BrickResult r = renderer.render(data, BrickJob{{0, 1, 1}, tile_footprint(preint, grid, {0, 1, 1}), {}});
  std::vector<float> rgba(r.tile.pixels.size() / 4);
  std::memcpy(rgba.data(), r.tile.pixels.data(), r.tile.pixels.size());
  float alpha = 0;
  for (std::size_t i = 3; i < rgba.size(); i += 4) alpha = std::max(alpha, rgba[i]);
  EXPECT_GT(alpha, 0.1f);
}

TEST(SkipEmpty, WithPreintegrationTheTableNodesAroundTheRangeCount) {
  // Every voxel 0.35: point sampling sees a(0.35) = 0. Pre-integrated with N = 11, the lookup
  // at s = 0.35 blends the nodes 0.3 and 0.4 (contract §11), and entries at node 0.4 hold the
  // opacity rising from s = 0.38: the tile is not transparent, so no brick may be skipped.
  VolumeInfo info;
  info.dims = {17, 17, 17};
  info.type = VoxelType::Float32;
  const std::vector<float> values(std::size_t(info.point_count()), 0.35f);
  std::vector<std::byte> bytes(values.size() * 4);
  std::memcpy(bytes.data(), values.data(), bytes.size());
  MemoryVolumeSource volume(info, std::move(bytes), "constant 0.35");
  Scene scene = test::perspective_scene(info, {-20, -25, 30});
  scene.window = std::array<double, 2>{0, 1};
  scene.transfer_function =
      TransferFunction({{0, 1, 0, 0, 0}, {0.38, 1, 0, 0, 0}, {0.39, 0, 1, 0, 0.9}, {1, 0, 1, 0, 0.9}});
  scene.render.brick_size = 8;
  scene.render.preintegrated = true;
  scene.render.preintegration_table = 11;
  const BrickGrid grid(info.dims, 8);
  const auto ranges = compute_brick_ranges(volume, grid);
  const FrameOutput all = render(scene, volume, {});
  const FrameOutput skipped = render(scene, volume, ranges);
  float alpha = 0;
  for (std::size_t i = 3; i < all.image.rgba.size(); i += 4) alpha = std::max(alpha, all.image.rgba[i]);
  ASSERT_GT(alpha, 0.1f) << "the table's node 0.4 is seen";
  EXPECT_EQ(skipped.stats.bricks_skipped_empty, 0);
  EXPECT_EQ(max_abs_difference(skipped.image, all.image), 0.0);
  // Widened to its nodes, a range still skips where those nodes see no opacity.
  const FrameSetup frame(scene, info, volume.default_window());
  EXPECT_FALSE(brick_is_empty({0.35, 0.35, false, false}, frame));
  EXPECT_FALSE(brick_is_empty({0.31, 0.32, false, false}, frame)) << "nodes 0.3 and 0.4";
  EXPECT_TRUE(brick_is_empty({0.21, 0.29, false, false}, frame)) << "nodes 0.2 and 0.3";
  EXPECT_FALSE(brick_is_empty({0.3, 0.3, false, false}, frame)) << "on node 0.3: float rounding may reach 0.4";
  scene.render.preintegrated = false;
  EXPECT_TRUE(brick_is_empty({0.35, 0.35, false, false}, FrameSetup(scene, info, volume.default_window())))
      << "point sampling: a(0.35) = 0";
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
