// The numerical extremes (contract §1–4), each held to a bound: the bricked CPU caster equals the
// double-precision reference, alpha stays in [0, 1], nothing is NaN.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include <sys/resource.h>

#include <nlohmann/json.hpp>

#include "agent/cpu/cpu_brick_renderer.h"
#include "agent/reference/reference_renderer.h"
#include "host/composite/cpu_compositor.h"
#include "host/frame/local_frame.h"
#include "host/render/grid_ray.h"
#include "host/render/sampling.h"
#include "host/render/tile_footprint.h"
#include "host/scene/scene_parser.h"
#include "host/volume/brick_data.h"
#include "host/volume/volume_source.h"
#include "tests/render/split_comparison.h"
#include "tests/render/test_scenes.h"

namespace bc {
namespace {

void expect_valid(const Image& im) {
  for (std::size_t i = 0; i < im.rgba.size(); i += 4) {
    const float a = im.rgba[i + 3];
    ASSERT_TRUE(a >= 0.0f && a <= 1.0f) << "alpha " << a;
    for (int c = 0; c < 3; ++c) ASSERT_TRUE(im.rgba[i + c] >= 0.0f && im.rgba[i + c] <= a + 1e-6f);
  }
}

TEST(Extremes, OpacityCorrectionIsStableForTinyAndHugeExponentsAndForOpaqueSlabs) {
  for (const double r : {1e-12, 1e-6, 1e-3, 0.25, 0.5, 1.0, 3.0, 64.0})
    for (const double a : {0.0, 1e-12, 1e-6, 0.3, 0.5, 1 - 1e-9, 1.0}) {
      // In long double, in the cancellation-free form (1 - pow(1 - x, e) loses tiny results).
      auto exact = [](long double x, long double e) { return x >= 1 ? 1.0 : double(-std::expm1(e * std::log1p(-x))); };
      const double d = sampling::corrected_alpha(a, r);
      const float af = float(a), rf = float(r);  // the float renderer sees these inputs
      const float f = sampling::corrected_alpha(af, rf);
      ASSERT_TRUE(d >= 0 && d <= 1 && f >= 0 && f <= 1) << a << " " << r;
      // Relative accuracy, also for tiny alphas (the expm1/log1p form keeps it there).
      EXPECT_LE(std::abs(d - exact(a, r)), 1e-13 * exact(a, r) + 1e-300) << a << " " << r;
      EXPECT_LE(std::abs(double(f) - exact(af, rf)), 1e-6 * exact(af, rf) + 1e-38) << a << " " << r;
    }
  EXPECT_EQ(sampling::corrected_alpha(1.0, 1e-9), 1.0);
  EXPECT_EQ(sampling::corrected_alpha(0.0, 64.0), 0.0);
}

TEST(Extremes, StepOfOneThousandthVoxel) {
  const auto volume = test::smooth_volume({9, 9, 9}, VoxelType::UInt8);
  Scene scene = test::perspective_scene(volume->info(), {-10, -12, 14}, 6, 5);
  scene.render.step = 1e-3;
  scene.render.brick_size = 4;
  const test::SplitComparison c = test::bricked_vs_reference(scene, *volume);
  EXPECT_LE(c.max_error, 1e-5);
  EXPECT_GT(c.stats.samples, 20000u);
  expect_valid(c.bricked);
}

TEST(Extremes, StepOfSixtyFourVoxels) {
  const auto volume = test::smooth_volume({130, 40, 40}, VoxelType::UInt8);
  Scene scene = test::orthographic_scene(volume->info(), {1, 0.1, 0.05}, 60, 12, 10);
  scene.render.step = 64;
  scene.render.brick_size = 16;
  const test::SplitComparison c = test::bricked_vs_reference(scene, *volume);
  EXPECT_LE(c.max_error, 1e-5);
  expect_valid(c.bricked);
}

TEST(Extremes, OpacityExactlyZeroAndExactlyOne) {
  const auto volume = test::smooth_volume({17, 17, 17}, VoxelType::UInt8);
  Scene scene = test::orthographic_scene(volume->info(), {0.3, 0.4, -1}, 40, 16, 16);
  scene.render.brick_size = 4;
  scene.transfer_function = TransferFunction({{0, 0.2, 0.4, 0.6, 1.0}, {1, 0.2, 0.4, 0.6, 1.0}});
  const test::SplitComparison opaque = test::bricked_vs_reference(scene, *volume);
  EXPECT_LE(opaque.max_error, 1e-5);
  int hit = 0;
  for (std::size_t i = 3; i < opaque.bricked.rgba.size(); i += 4)
    if (opaque.bricked.rgba[i] > 0) {
      EXPECT_EQ(opaque.bricked.rgba[i], 1.0f) << "an opaque slab makes every hit pixel exactly opaque";
      ++hit;
    }
  EXPECT_GT(hit, 0);
  scene.transfer_function = TransferFunction({{0, 1, 1, 1, 0.0}, {1, 1, 1, 1, 0.0}});
  const test::SplitComparison clear = test::bricked_vs_reference(scene, *volume);
  for (float v : clear.bricked.rgba) EXPECT_EQ(v, 0.0f);
}

TEST(Extremes, SmallestVolumesAndBrickSizeOne) {
  for (const Index3 dims : {Index3{2, 2, 2}, Index3{2, 17, 13}, Index3{13, 2, 2}}) {
    const auto volume = test::smooth_volume(dims, VoxelType::Float32);
    Scene scene = test::perspective_scene(volume->info(), {-5, -7, 9}, 9, 7);
    scene.render.step = 0.1;
    for (const std::int64_t b : {1, 4}) {
      scene.render.brick_size = b;
      EXPECT_LE(test::bricked_vs_reference(scene, *volume).max_error, 1e-5)
          << dims[0] << "x" << dims[1] << "x" << dims[2] << " b" << b;
    }
  }
}

TEST(Extremes, OneByOneImage) {
  const auto volume = test::smooth_volume({17, 17, 17}, VoxelType::UInt8);
  Scene scene = test::perspective_scene(volume->info(), {-20, -25, 30}, 1, 1);
  scene.render.brick_size = 4;
  const test::SplitComparison c = test::bricked_vs_reference(scene, *volume);
  EXPECT_LE(c.max_error, 1e-5);
  EXPECT_GT(c.stats.samples, 0u);
}

TEST(Extremes, CameraAMillionUnitsAway) {
  const auto volume = test::smooth_volume({17, 19, 15}, VoxelType::UInt8);
  const VolumeInfo& v = volume->info();
  Scene ortho = test::orthographic_scene(v, {0.5, -0.7, 0.4}, 30, 16, 12);
  ortho.camera.eye = ortho.camera.target - glm::normalize(glm::dvec3(0.5, -0.7, 0.4)) * 1e6;
  ortho.render.brick_size = 4;
  EXPECT_LE(test::bricked_vs_reference(ortho, *volume).max_error, 1e-5);
  Scene persp = test::perspective_scene(v, ortho.camera.eye, 16, 12);
  persp.camera.fov_y = 0.002;
  persp.render.brick_size = 4;
  EXPECT_LE(test::bricked_vs_reference(persp, *volume).max_error, 1e-5);
}

TEST(Extremes, CameraAMillionthFromAFaceAndOnACorner) {
  const auto volume = test::smooth_volume({17, 17, 17}, VoxelType::UInt8);
  Scene near = test::perspective_scene(volume->info(), {-1e-6, 7.3, 8.1}, 12, 10);
  near.camera.target = {16, 8, 8};
  near.camera.fov_y = 90;
  near.render.brick_size = 4;
  EXPECT_LE(test::bricked_vs_reference(near, *volume).max_error, 1e-5);
  Scene corner = test::perspective_scene(volume->info(), {0, 0, 0}, 12, 10);
  corner.camera.target = {16, 16, 16};
  corner.camera.fov_y = 80;
  corner.render.brick_size = 4;
  EXPECT_LE(test::bricked_vs_reference(corner, *volume).max_error, 1e-5);
}

std::unique_ptr<VolumeSource> with_special_values(const Index3& dims) {
  const auto smooth = test::smooth_volume(dims, VoxelType::Float32);
  std::vector<std::byte> bytes(static_cast<std::size_t>(smooth->info().point_count()) * 4);
  smooth->read(smooth->info().whole(), bytes);
  const float specials[] = {std::nanf(""), INFINITY, -INFINITY};
  for (std::size_t i = 0, n = bytes.size() / 4; i < n; i += 37) std::memcpy(&bytes[4 * i], &specials[(i / 37) % 3], 4);
  return std::make_unique<MemoryVolumeSource>(smooth->info(), std::move(bytes), "special values");
}

TEST(Extremes, NanAndInfinityVoxels) {
  const auto volume = with_special_values({19, 17, 15});
  Scene scene = test::perspective_scene(volume->info(), {-20, -25, 30}, 16, 12);
  scene.render.brick_size = 5;
  const test::SplitComparison c = test::bricked_vs_reference(scene, *volume);
  EXPECT_LE(c.max_error, 1e-5);
  expect_valid(c.bricked);
  const ValueRange w = volume->default_window();
  EXPECT_TRUE(std::isfinite(w.lo) && std::isfinite(w.hi)) << "the default window ignores NaN and Inf";
}

// contract §4: a transparent (NaN) sample is still taken and the termination test runs after
// it. A ray whose alpha in front already meets tau stops at its first sample in the brick even
// when that sample is NaN, for nearest as for trilinear sampling.
TEST(Extremes, NanFirstSampleStillEndsARayOpaqueInFront) {
  VolumeInfo info;
  info.dims = {17, 9, 9};
  info.type = VoxelType::Float32;
  std::vector<float> values(std::size_t(info.point_count()));
  for (std::size_t n = 0; n < values.size(); ++n) values[n] = n % 17 <= 1 ? std::nanf("") : 1.0f;
  std::vector<std::byte> bytes(values.size() * 4);
  std::memcpy(bytes.data(), values.data(), bytes.size());
  const MemoryVolumeSource volume(info, std::move(bytes), "nan front planes");
  // Rays along +x: the first sample in D is at g_x = 0, whose nearest voxel and trilinear cell are NaN.
  Scene scene = test::orthographic_scene(info, {1, 0, 0}, 10, 12, 12);
  scene.window = std::array<double, 2>{0, 1};
  scene.transfer_function = TransferFunction({{0, 1, 1, 1, 0.5}, {1, 1, 1, 1, 0.5}});
  scene.render.brick_size = 8;
  scene.render.tau = 0.99;
  for (const Interpolation interpolation : {Interpolation::Nearest, Interpolation::Trilinear}) {
    scene.render.interpolation = interpolation;
    const FrameSetup frame(scene, info, volume.default_window());
    const BrickGrid grid(info.dims, 8);
    const Index3 brick{0, 0, 0};
    const TileRect rect = tile_footprint(frame, grid, brick);
    const std::vector<float> alpha_in(std::size_t(rect.pixel_count()), 0.999f);
    std::uint64_t rays = 0;  // rays owning a sample in the brick: each must take exactly one
    for (int y = 0; y < rect.height; ++y)
      for (int x = 0; x < rect.width; ++x) {
        const auto run =
            owned_samples(to_grid(frame.rays.ray(rect.x + x, rect.y + y), info), owned_box(grid, brick), frame.dt);
        rays += run.first <= run.last;
      }
    ASSERT_GT(rays, 0u);
    CpuBrickRenderer renderer(1);
    renderer.begin_frame(frame, grid);
    const BrickResult r =
        renderer.render(load_brick(volume, grid, brick, frame.ghost), BrickJob{brick, rect, alpha_in});
    const char* name = interpolation == Interpolation::Nearest ? "nearest" : "trilinear";
    EXPECT_EQ(r.samples, rays) << name;
    float largest = 0;
    for (std::int64_t i = 0; i < rect.pixel_count(); ++i)
      for (const float v : r.tile.pixel(i)) largest = std::max(largest, v);
    EXPECT_EQ(largest, 0.0f) << name << ": only the NaN sample was to be taken";
  }
}

TEST(Extremes, WindowWithLoEqualHi) {
  const auto volume = test::smooth_volume({17, 17, 17}, VoxelType::UInt8);
  Scene scene = test::perspective_scene(volume->info(), {-20, -25, 30}, 12, 10);
  scene.render.brick_size = 4;
  const test::SplitComparison c = test::bricked_vs_reference(scene, *volume, ValueRange{128, 128});
  EXPECT_LE(c.max_error, 1e-5);
  EXPECT_EQ(sampling::normalise(127.0, 128.0, 128.0), 0.0);
  EXPECT_EQ(sampling::normalise(128.0, 128.0, 128.0), 1.0);
}

TEST(Extremes, RepeatedTransferFunctionPointsAreRightContinuous) {
  const TransferFunction tf({{0, 0, 0, 0, 0}, {0.5, 1, 0, 0, 0.1}, {0.5, 0, 1, 0, 0.9}, {1, 0, 0, 1, 0.2}});
  EXPECT_DOUBLE_EQ(tf.evaluate(0.5)[3], 0.9);
  EXPECT_DOUBLE_EQ(tf.evaluate(0.5)[1], 1.0);
  EXPECT_NEAR(tf.evaluate(0.5 - 1e-12)[3], 0.1, 1e-9);
  const auto volume = test::smooth_volume({17, 17, 17}, VoxelType::UInt16);
  Scene scene = test::perspective_scene(volume->info(), {-20, -25, 30}, 12, 10);
  scene.transfer_function = tf;
  scene.render.brick_size = 4;
  EXPECT_LE(test::bricked_vs_reference(scene, *volume).max_error, 1e-5);
}

TEST(Extremes, SpacingOfAMillionthAndOfAMillion) {
  for (const double sp : {1e-6, 1e6}) {
    const auto volume = test::smooth_volume({17, 15, 13}, VoxelType::Int16, {sp, sp * 1.5, sp}, {sp * 3, -sp, 0});
    const VolumeInfo& v = volume->info();
    Scene scene = test::perspective_scene(v, v.origin + glm::dvec3(-20, -25, 30) * sp, 12, 10);
    scene.render.brick_size = 4;
    const test::SplitComparison c = test::bricked_vs_reference(scene, *volume);
    EXPECT_LE(c.max_error, 1e-5) << "spacing " << sp;
    EXPECT_GT(c.stats.samples, 0u);
  }
}

FrameOutput render_bricked(const Scene& scene, const VolumeSource& volume);

// Quantised tiles: each tile is rounded once (rgba8: 1/510 per channel; rgba16f: 2^-11
// relative, at most 2^-12 below 1), and compositing adds at most one rounding of colour and one
// of alpha per brick a ray crosses. Many thin layers (bricks of 4 cells, 16 along each ray)
// near full opacity is the worst case; the measured error stays far below that bound.
TEST(Extremes, QuantisedTileFormatsKeepTheirBoundOverManyThinLayers) {
  const auto volume = test::smooth_volume({65, 65, 65}, VoxelType::UInt8);
  Scene scene = test::orthographic_scene(volume->info(), {0, 0, -1}, 70, 32, 32);
  scene.transfer_function = TransferFunction({{0, 0.9, 0.6, 0.3, 0.08}, {1, 0.3, 0.6, 0.9, 0.12}});
  scene.render.brick_size = 4;
  const FrameOutput exact = render_bricked(scene, *volume);
  double max_alpha = 0;
  for (std::size_t i = 3; i < exact.image.rgba.size(); i += 4)
    max_alpha = std::max(max_alpha, double(exact.image.rgba[i]));
  EXPECT_GT(max_alpha, 0.99) << "the layers must reach near full opacity";
  const int layers = 16;
  for (const auto& [format, step] :
       {std::pair{TileFormat::RGBA16F, 1.0 / 4096}, std::pair{TileFormat::RGBA8, 1.0 / 510}}) {
    scene.render.tile_format = format;
    const double error = max_abs_difference(render_bricked(scene, *volume).image, exact.image);
    EXPECT_LE(error, 2 * layers * step) << to_string(format);
    EXPECT_GT(error, 0) << to_string(format) << " must actually quantise";
    std::printf("%s over %d layers: max error %.2e (bound %.2e)\n", to_string(format), layers, error,
                2 * layers * step);
  }
}

FrameOutput render_bricked(const Scene& scene, const VolumeSource& volume) {
  const FrameSetup frame(scene, volume.info(), volume.default_window());
  CpuBrickRenderer renderer(2);
  CpuCompositor compositor;
  return render_local_frame(frame, volume, renderer, compositor);
}

TEST(Extremes, MoreThanTwoToTheThirtyTwoVoxelsRenderWithBoundedMemory) {
  // 4096 x 4096 x 512 = 2^33 points, seen near its far corner: only the bricks on screen are
  // generated, one at a time, at indices beyond 2^32.
  Scene scene = parse_scene(nlohmann::json::parse(R"({
    "volume": {"procedural": "marschner-lobb", "dims": [4096, 4096, 512], "type": "uint8"},
    "transfer_function": {"points": [[0, 0, 0, 0.2, 0.02], [0.5, 1, 0.9, 0.2, 0.5], [1, 1, 1, 1, 0.2]]},
    "camera": {"projection": "orthographic", "eye": [4040, 4050, 2000], "target": [4040, 4050, 0], "up": [0, 1, 0],
               "height": 90},
    "image": {"width": 24, "height": 24},
    "render": {"step": 4, "brick_size": 64}
  })"),
                            "huge volume", "/");
  const auto volume = open_volume(scene.volume);
  ASSERT_GT(volume->info().point_count(), std::int64_t(1) << 32);
  const FrameOutput a = render_bricked(scene, *volume);
  scene.render.brick_size = 48;
  const FrameOutput b = render_bricked(scene, *volume);
  EXPECT_GT(a.stats.samples, 0u);
  EXPECT_EQ(a.stats.samples + a.stats.samples_skipped, b.stats.samples + b.stats.samples_skipped)
      << "the split changes nothing";
  EXPECT_LE(max_abs_difference(a.image, b.image), 1e-5);
  EXPECT_LT(a.stats.bricks_rendered, 64) << "only bricks on screen are read";
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  EXPECT_LT(usage.ru_maxrss, 1536 * 1024) << "peak memory (KiB): the volume itself is 8 GiB";
}

}  // namespace
}  // namespace bc
