// The Vulkan caster takes exactly the CPU caster's samples (contract §4): per brick, the same
// sample count and tiles equal to 1e-4 per channel, over every voxel type, both projections,
// an eye inside the volume, early termination from alpha_in, every tile format and bricks
// that do not divide the dims; with levels of detail (contract §13), each brick from its level.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include <gtest/gtest.h>

#include "agent/cpu/cpu_brick_renderer.h"
#include "agent/reference/reference_renderer.h"
#include "agent/vulkan/vulkan_brick_renderer.h"
#include "host/composite/cpu_compositor.h"
#include "host/error.h"
#include "host/frame/local_frame.h"
#include "host/render/brick_lod.h"
#include "host/render/grid_ray.h"
#include "host/render/tile_footprint.h"
#include "host/volume/volume_pyramid.h"
#include "host/vulkan/vulkan_compositor.h"
#include "tests/render/test_scenes.h"
#include "tests/vulkan/vulkan_test_device.h"

namespace bc {
namespace {

struct Comparison {
  double max_difference = 0;  // decoded tile channels, CPU vs Vulkan
  std::uint64_t cpu_samples = 0, vulkan_samples = 0;
  std::uint64_t cpu_skipped = 0, vulkan_skipped = 0;  // contract §7.3, in empty macrocells
  std::int64_t bricks = 0;
  std::int64_t brick_sample_mismatches = 0;   // bricks whose samples taken or skipped differ
  std::int64_t encoding_mismatches = 0;       // quantised tiles != Tile::encode of Vulkan's rgba32f tile
  std::vector<std::int64_t> bricks_at_level;  // contract §13: bricks compared at each level
};

// Renders every brick with both casters, in obstacle-flag order, each from the alpha the CPU
// compositor accumulated in front of it (as the frame loop does when tau < 1). With levels of
// detail (render.lod_max_level > 0), each brick is read from its level of `pyramid`.
Comparison compare_bricks(const Scene& scene, const VolumeSource& volume, VulkanBrickRendererOptions options = {},
                          const VolumePyramid* pyramid = nullptr) {
  const FrameSetup frame(scene, volume.info(), volume.default_window());
  const BrickGrid grid(frame.volume.dims, frame.render.brick_size);
  CpuBrickRenderer cpu(2);
  const auto vulkan = make_vulkan_brick_renderer(test::vulkan_context(), options);
  cpu.begin_frame(frame, grid);
  vulkan->begin_frame(frame, grid);
  // For quantised formats: the same frame in rgba32f, to check the shader's encoding exactly.
  Scene scene32 = scene;
  scene32.render.tile_format = TileFormat::RGBA32F;
  const FrameSetup frame32(scene32, volume.info(), volume.default_window());
  const auto vulkan32 = make_vulkan_brick_renderer(test::vulkan_context(), options);
  vulkan32->begin_frame(frame32, grid);
  const bool quantised = scene.render.tile_format != TileFormat::RGBA32F;

  CpuCompositor compositor;
  compositor.begin(frame.image.width, frame.image.height);
  Comparison out;
  out.bricks_at_level.assign(std::size_t(frame.render.lod_max_level) + 1, 0);
  std::vector<float> alpha;
  for (const sched::BrickId id : visibility_dag(frame, grid).topological_order()) {
    const Index3 brick = grid.index(id);
    BrickJob job{brick, tile_footprint(frame, grid, brick), {}};
    if (job.rect.empty()) continue;
    if (frame.render.tau < 1) {
      alpha.assign(std::size_t(job.rect.pixel_count()), 0.0f);
      compositor.read_alpha(job.rect, alpha);
      job.alpha_in = alpha;
    }
    const int level = brick_lod_level(frame, grid, brick);
    const BrickData data = load_brick(level > 0 ? pyramid->level(level) : volume, grid, brick, frame.ghost, level);
    ++out.bricks_at_level[std::size_t(level)];
    const BrickResult a = cpu.render(data, job);
    const BrickResult b = vulkan->render(data, job);
    EXPECT_EQ(b.tile.rect, job.rect);
    EXPECT_EQ(b.tile.format, scene.render.tile_format);
    EXPECT_EQ(b.tile.pixels.size(), a.tile.pixels.size());
    ++out.bricks;
    // contract §7.3: one rule, so the same samples skipped in empty macrocells too.
    out.cpu_samples += a.samples;
    out.vulkan_samples += b.samples;
    out.cpu_skipped += a.samples_skipped;
    out.vulkan_skipped += b.samples_skipped;
    if (a.samples != b.samples || a.samples_skipped != b.samples_skipped) ++out.brick_sample_mismatches;
    for (std::int64_t i = 0; i < job.rect.pixel_count(); ++i) {
      const auto p = a.tile.pixel(i), q = b.tile.pixel(i);
      for (int c = 0; c < 4; ++c) out.max_difference = std::max(out.max_difference, double(std::abs(p[c] - q[c])));
    }
    if (quantised) {
      const BrickResult f = vulkan32->render(data, job);
      std::vector<float> rgba(std::size_t(job.rect.pixel_count()) * 4);
      std::memcpy(rgba.data(), f.tile.pixels.data(), rgba.size() * sizeof(float));
      if (Tile::encode(job.rect, scene.render.tile_format, rgba).pixels != b.tile.pixels) ++out.encoding_mismatches;
    }
    compositor.composite(a.tile);
  }
  return out;
}

// 1e-4, plus one quantisation step where CPU and GPU floats straddle a rounding boundary of a
// quantised format (half: the spacing of values in [0.5, 1]).
double tolerance(TileFormat f) {
  switch (f) {
    case TileFormat::RGBA32F:
      return 1e-4;
    case TileFormat::RGBA16F:
      return 1e-4 + 1.0 / 2048;
    case TileFormat::RGBA8:
      return 1e-4 + 1.0 / 255;
  }
  return 1e-4;
}

Comparison expect_same_as_cpu(const Scene& scene, const VolumeSource& volume, const VolumePyramid* pyramid = nullptr) {
  const Comparison c = compare_bricks(scene, volume, {}, pyramid);
  EXPECT_GT(c.bricks, 1);
  EXPECT_GT(c.cpu_samples, 0u);
  EXPECT_EQ(c.vulkan_samples, c.cpu_samples);
  EXPECT_EQ(c.vulkan_skipped, c.cpu_skipped);
  EXPECT_EQ(c.brick_sample_mismatches, 0);
  EXPECT_EQ(c.encoding_mismatches, 0);
  EXPECT_LE(c.max_difference, tolerance(scene.render.tile_format));
  return c;
}

class RenderEveryVoxelType : public ::testing::TestWithParam<VoxelType> {};

TEST_P(RenderEveryVoxelType, PerspectiveOnDimsBricksDoNotDivide) {
  const auto volume = test::smooth_volume({29, 23, 19}, GetParam());
  expect_same_as_cpu(test::brick_perspective_scene(volume->info(), {-25, -40, 45}, 8), *volume);
}

TEST_P(RenderEveryVoxelType, OrthographicWithAnisotropicSpacing) {
  const auto volume = test::smooth_volume({23, 29, 17}, GetParam(), {0.7, 1.1, 1.9}, {-5, 3, 1});
  expect_same_as_cpu(test::brick_orthographic_scene(volume->info(), {0.6, -0.5, -0.62}, 45, 7), *volume);
}

TEST_P(RenderEveryVoxelType, NearestInterpolation) {
  const auto volume = test::smooth_volume({21, 19, 17}, GetParam());
  Scene scene = test::brick_perspective_scene(volume->info(), {30, -20, 25}, 8);
  scene.render.interpolation = Interpolation::Nearest;
  expect_same_as_cpu(scene, *volume);
}

INSTANTIATE_TEST_SUITE_P(Types, RenderEveryVoxelType,
                         ::testing::Values(VoxelType::UInt8, VoxelType::UInt16, VoxelType::Int16, VoxelType::Float32),
                         [](const auto& info) { return std::string(to_string(info.param)); });

TEST(VulkanBrickRenderer, EyeInsideTheVolume) {
  const auto volume = test::smooth_volume({29, 31, 23}, VoxelType::UInt16);
  Scene scene = test::brick_perspective_scene(volume->info(), {10.3, 14.7, 9.1}, 8);
  scene.camera.target = {25, 25, 18};
  scene.camera.fov_y = 100;
  expect_same_as_cpu(scene, *volume);
}

TEST(VulkanBrickRenderer, EyeExactlyOnABrickCorner) {
  const auto volume = test::smooth_volume({25, 25, 25}, VoxelType::UInt8);
  Scene scene = test::brick_perspective_scene(volume->info(), {8, 16, 8}, 8);
  scene.camera.target = {22, 20, 2};
  scene.camera.fov_y = 120;
  expect_same_as_cpu(scene, *volume);
}

TEST(VulkanBrickRenderer, OrthographicDownAnAxisWithRaysOnBrickFaces) {
  // 25^3 points, height 24 over 24 x 24 pixels: pixel centres 1 apart, at half-integers from
  // the camera (contract §3), so the camera sits half a pixel off the centre (12.5 across the ray):
  // rays exactly at the integers 1..24 across, 8, 16 and 24 (= dims - 1) on brick faces.
  const auto volume = test::smooth_volume({25, 25, 25}, VoxelType::UInt8);
  for (const glm::dvec3 dir : {glm::dvec3(0, 0, 1), glm::dvec3(-1, 0, 0)}) {
    SCOPED_TRACE(testing::Message() << "direction " << dir.x << "," << dir.y << "," << dir.z);
    const int along = dir.x != 0 ? 0 : 2;
    Scene scene = test::brick_orthographic_scene(volume->info(), dir, 24, 8);
    for (int a = 0; a < 3; ++a)
      if (a != along) scene.camera.target[a] += 0.5;
    scene.camera.eye = scene.camera.target - dir * 20.0;
    scene.image.width = scene.image.height = 24;
    scene.render.step = 1;
    const FrameSetup frame(scene, volume->info(), volume->default_window());
    int on_edge = 0, on_face_only = 0;
    for (int y = 0; y < 24; ++y)
      for (int x = 0; x < 24; ++x) {
        const GridRay r = to_grid(frame.rays.ray(x, y), frame.volume);
        int on = 0;
        for (int a = 0; a < 3; ++a)
          if (a != along && r.o[a] == 8 * std::round(r.o[a] / 8)) ++on;
        on_edge += on == 2;
        on_face_only += on == 1;
      }
    EXPECT_EQ(on_edge, 3 * 3);            // 8, 16, 24 on both axes across
    EXPECT_EQ(on_face_only, 2 * 3 * 21);  // one of them on one axis, any other of 1..24 on the other
    expect_same_as_cpu(scene, *volume);
  }
}

TEST(VulkanBrickRenderer, EarlyTerminationFromAccumulatedAlpha) {
  const auto volume = test::smooth_volume({27, 25, 21}, VoxelType::UInt8);
  Scene scene = test::brick_perspective_scene(volume->info(), {-30, 35, 40}, 8);
  scene.render.tau = 0.8;
  expect_same_as_cpu(scene, *volume);
}

TEST(VulkanBrickRenderer, FloatNanAndInfinityVoxels) {
  const auto volume = test::smooth_volume({23, 21, 19}, VoxelType::Float32, {1, 1, 1}, {0, 0, 0}, true);
  expect_same_as_cpu(test::brick_perspective_scene(volume->info(), {-20, 30, 35}, 8), *volume);
  Scene nearest = test::brick_perspective_scene(volume->info(), {-20, 30, 35}, 8);
  nearest.render.interpolation = Interpolation::Nearest;
  expect_same_as_cpu(nearest, *volume);
}

// contract §4: a NaN sample is taken and the termination test runs after it. Brick 0 on x turns
// every ray opaque past tau; brick 1's first sample is NaN, so each ray takes just that one.
TEST(VulkanBrickRenderer, NanFirstSampleBehindAnOpaqueBrickEndsTheRayAsOnTheCpu) {
  VolumeInfo info;
  info.dims = {17, 9, 9};
  info.type = VoxelType::Float32;
  std::vector<float> values(std::size_t(info.point_count()));
  for (std::size_t n = 0; n < values.size(); ++n) values[n] = n % 17 == 8 || n % 17 == 9 ? std::nanf("") : 1.0f;
  std::vector<std::byte> bytes(values.size() * 4);
  std::memcpy(bytes.data(), values.data(), bytes.size());
  const MemoryVolumeSource volume(info, std::move(bytes), "nan planes at x = 8, 9");
  Scene scene = test::brick_orthographic_scene(info, {1, 0, 0}, 10, 8);
  scene.window = std::array<double, 2>{0, 1};
  scene.transfer_function = TransferFunction({{0, 1, 1, 1, 0.5}, {1, 1, 1, 1, 0.5}});
  scene.render.tau = 0.9;
  for (const Interpolation interpolation : {Interpolation::Nearest, Interpolation::Trilinear}) {
    scene.render.interpolation = interpolation;
    expect_same_as_cpu(scene, volume);
  }
}

TEST(VulkanBrickRenderer, GeneralOpacityCorrection) {
  // step 0.7 voxels: alpha = 1 - (1 - a)^0.7 through the shader's log1p / expm1.
  const auto volume = test::smooth_volume({25, 23, 21}, VoxelType::Int16);
  Scene scene = test::brick_perspective_scene(volume->info(), {35, 30, -25}, 8);
  scene.render.step = 0.7;
  scene.render.reference_distance = 1.3;
  expect_same_as_cpu(scene, *volume);
}

class RenderEveryTileFormat : public ::testing::TestWithParam<TileFormat> {};

TEST_P(RenderEveryTileFormat, EncodedAsTileEncodes) {
  const auto volume = test::smooth_volume({25, 23, 21}, VoxelType::UInt8);
  Scene scene = test::brick_perspective_scene(volume->info(), {-25, -30, 30}, 8);
  scene.render.tile_format = GetParam();
  scene.render.tau = 0.95;
  expect_same_as_cpu(scene, *volume);
}

INSTANTIATE_TEST_SUITE_P(Formats, RenderEveryTileFormat,
                         ::testing::Values(TileFormat::RGBA32F, TileFormat::RGBA16F, TileFormat::RGBA8),
                         [](const auto& info) { return std::string(to_string(info.param)); });

TEST(VulkanBrickRenderer, HardwareTrilinearTakesTheSameSamplesApproximately) {
  // The hardware filter's weights may be coarse (8 bits for UNORM8 on lavapipe): the same
  // samples, close values. A continuous transfer function, so a small value error stays small.
  for (const VoxelType type : {VoxelType::UInt8, VoxelType::UInt16, VoxelType::Int16, VoxelType::Float32}) {
    const auto volume = test::smooth_volume({25, 23, 21}, type);
    Scene scene = test::brick_perspective_scene(volume->info(), {-25, -30, 30}, 8);
    scene.transfer_function =
        TransferFunction({{0.0, 0.0, 0.0, 0.0, 0.0}, {0.4, 1.0, 0.5, 0.2, 0.1}, {1.0, 0.2, 0.8, 1.0, 0.5}});
    scene.render.interpolation = Interpolation::TrilinearHardware;
    const Comparison c = compare_bricks(scene, *volume);
    EXPECT_EQ(c.vulkan_samples, c.cpu_samples) << to_string(type);
    EXPECT_LE(c.max_difference, 0.02) << to_string(type);
  }
}

TEST(VulkanBrickRenderer, WorkgroupBalancingCoversEveryPixelOnce) {
  // Interleaving workgroups only reorders them: the tiles equal the unbalanced dispatch's.
  const auto volume = test::smooth_volume({29, 23, 19}, VoxelType::UInt8);
  const Scene scene = test::brick_perspective_scene(volume->info(), {-25, -40, 45}, 16);
  const FrameSetup frame(scene, volume->info(), volume->default_window());
  const BrickGrid grid(frame.volume.dims, frame.render.brick_size);
  const auto balanced = make_vulkan_brick_renderer(test::vulkan_context(), {.balance_workgroups = true});
  const auto plain = make_vulkan_brick_renderer(test::vulkan_context(), {.balance_workgroups = false});
  balanced->begin_frame(frame, grid);
  plain->begin_frame(frame, grid);
  std::uint64_t samples = 0;
  for (std::int64_t id = 0; id < grid.brick_count(); ++id) {
    const Index3 brick = grid.index(id);
    const BrickJob job{brick, tile_footprint(frame, grid, brick), {}};
    const BrickData data = load_brick(*volume, grid, brick);
    const BrickResult a = balanced->render(data, job), b = plain->render(data, job);
    EXPECT_EQ(a.tile.pixels, b.tile.pixels) << "brick " << id;
    EXPECT_EQ(a.samples, b.samples) << "brick " << id;
    samples += a.samples;
  }
  EXPECT_GT(samples, 0u);
}

TEST(VulkanBrickRenderer, WholeFrameWithVulkanCompositorEqualsCpu) {
  const auto volume = test::smooth_volume({29, 23, 19}, VoxelType::UInt16);
  Scene scene = test::brick_perspective_scene(volume->info(), {-25, -40, 45}, 8);
  scene.render.tau = 0.9;
  // The whole-frame path cannot skip opaque footprints (vulkan_frame.h): without the skip both
  // take the same samples.
  scene.render.skip_opaque = false;
  const FrameSetup frame(scene, volume->info(), volume->default_window());
  CpuBrickRenderer cpu(2);
  CpuCompositor cpu_compositor;
  const auto vulkan = make_vulkan_brick_renderer(test::vulkan_context());
  const auto vulkan_compositor = make_vulkan_compositor(test::vulkan_context());
  const FrameOutput a = render_local_frame(frame, *volume, cpu, cpu_compositor);
  const FrameOutput b = render_local_frame(frame, *volume, *vulkan, *vulkan_compositor);
  EXPECT_EQ(b.stats.renderer, "vulkan");
  EXPECT_EQ(b.stats.device, test::vulkan_context()->device_name());
  EXPECT_EQ(b.stats.samples, a.stats.samples + a.stats.samples_skipped);
  EXPECT_GT(a.stats.samples, 0u);
  EXPECT_LE(max_abs_difference(a.image, b.image), 1e-4);
}

// contract §10 gradient shading and §11 pre-integration on the device: per brick, the CPU caster's
// samples and tiles within 1e-4 (expect_same_as_cpu), for two brick sizes; bricks carry the
// ghost layers the frame asks for (G = 1 shading, ceil(step) pre-integration).
struct LitCase {
  std::int64_t brick;
  double step;
};
class LitEveryBrickSize : public ::testing::TestWithParam<LitCase> {};

Scene lit_scene(const VolumeInfo& info, const LitCase& c, bool shade, bool preint) {
  Scene scene = test::brick_perspective_scene(info, {-30, -45, 60}, c.brick);
  scene.render.step = c.step;
  scene.render.tau = 0.95;  // early termination from alpha_in too
  scene.shading.enabled = shade;
  scene.render.preintegrated = preint;
  scene.render.preintegration_table = 64;
  return scene;
}

TEST_P(LitEveryBrickSize, ShadedUint8EqualsCpu) {
  const auto volume = test::smooth_volume({29, 23, 19}, VoxelType::UInt8);
  expect_same_as_cpu(lit_scene(volume->info(), GetParam(), true, false), *volume);
}

TEST_P(LitEveryBrickSize, ShadedOrthographicAnisotropicUint16EqualsCpu) {
  const auto volume = test::smooth_volume({29, 23, 19}, VoxelType::UInt16, {0.7, 1.3, 2.1}, {-5, 3, 1});
  Scene scene = test::brick_orthographic_scene(volume->info(), {0.6, -0.5, -0.62}, 60, GetParam().brick);
  scene.render.step = GetParam().step;
  scene.shading.enabled = true;
  scene.shading.shininess = 7.5;  // not a whole power
  expect_same_as_cpu(scene, *volume);
}

TEST_P(LitEveryBrickSize, ShadedFloat32WithNanAndInfinityEqualsCpu) {
  const auto volume = test::smooth_volume({29, 23, 19}, VoxelType::Float32, {1, 1, 1}, {0, 0, 0}, true);
  expect_same_as_cpu(lit_scene(volume->info(), GetParam(), true, false), *volume);
}

TEST_P(LitEveryBrickSize, PreintegratedInt16EqualsCpu) {
  const auto volume = test::smooth_volume({29, 23, 19}, VoxelType::Int16);
  expect_same_as_cpu(lit_scene(volume->info(), GetParam(), false, true), *volume);
}

TEST_P(LitEveryBrickSize, PreintegratedFloat32WithNanAndInfinityEqualsCpu) {
  const auto volume = test::smooth_volume({29, 23, 19}, VoxelType::Float32, {1, 1, 1}, {0, 0, 0}, true);
  expect_same_as_cpu(lit_scene(volume->info(), GetParam(), false, true), *volume);
}

TEST_P(LitEveryBrickSize, ShadedAndPreintegratedUint8EqualsCpu) {
  const auto volume = test::smooth_volume({29, 23, 19}, VoxelType::UInt8);
  expect_same_as_cpu(lit_scene(volume->info(), GetParam(), true, true), *volume);
}

TEST_P(LitEveryBrickSize, ShadedAndPreintegratedNearestEqualsCpu) {
  const auto volume = test::smooth_volume({29, 23, 19}, VoxelType::UInt16);
  Scene scene = lit_scene(volume->info(), GetParam(), true, true);
  scene.render.interpolation = Interpolation::Nearest;
  expect_same_as_cpu(scene, *volume);
}

INSTANTIATE_TEST_SUITE_P(Bricks, LitEveryBrickSize, ::testing::Values(LitCase{7, 0.5}, LitCase{16, 1.7}),
                         [](const auto& info) { return "brick" + std::to_string(info.param.brick); });

// contract §13 on the device: a brick of level l samples its level's voxels at g / 2^l, with level
// 0's samples (dt, ownership, membership) and opacity correction. Per brick, the CPU caster's
// sample count and tile within 1e-4 (expect_same_as_cpu), bricks at levels 1 and 2 among them.
Scene lod_scene(Scene scene) {
  scene.render.lod_max_level = 2;
  scene.render.lod_pixel_ratio = 3.5;
  return scene;
}

Comparison expect_lod_same_as_cpu(const Scene& scene, const VolumeSource& volume) {
  const FrameSetup frame(scene, volume.info(), volume.default_window());
  const VolumePyramid pyramid(scene.volume, volume, scene.render.lod_max_level, frame.window);
  const Comparison c = expect_same_as_cpu(scene, volume, &pyramid);
  EXPECT_GT(c.bricks_at_level.at(1), 0) << "no brick at level 1: this proves little";
  EXPECT_GT(c.bricks_at_level.at(2), 0) << "no brick at level 2: this proves little";
  return c;
}

TEST_P(RenderEveryVoxelType, LevelsOfDetailTakeTheCpuSamplesFromEachBricksLevel) {
  const auto volume = test::smooth_volume({29, 23, 19}, GetParam());
  expect_lod_same_as_cpu(lod_scene(test::brick_perspective_scene(volume->info(), {-25, -40, 45}, 8)), *volume);
}

TEST(VulkanBrickRenderer, LevelsOfDetailNearestOrthographicShadedAndPreintegratedEqualCpu) {
  const auto volume = test::smooth_volume({29, 23, 19}, VoxelType::UInt16);
  Scene nearest = lod_scene(test::brick_perspective_scene(volume->info(), {-25, -40, 45}, 8));
  nearest.render.interpolation = Interpolation::Nearest;
  expect_lod_same_as_cpu(nearest, *volume);
  // Orthographic: one level for every brick (a pixel is height / H everywhere), 4 voxels a pixel.
  const auto aniso = test::smooth_volume({23, 29, 17}, VoxelType::Int16, {0.7, 1.1, 1.9}, {-5, 3, 1});
  Scene ortho = test::brick_orthographic_scene(aniso->info(), {0.6, -0.5, -0.62}, 45, 7);
  ortho.render.lod_max_level = 3;
  ortho.render.lod_pixel_ratio = 4 * 0.7 / (45.0 / 40);
  const FrameSetup of(ortho, aniso->info(), aniso->default_window());
  const VolumePyramid op(ortho.volume, *aniso, 3, of.window);
  const Comparison c = expect_same_as_cpu(ortho, *aniso, &op);
  EXPECT_EQ(c.bricks_at_level.at(2), c.bricks);
  // §10's gradients on the level's grid (its spacing), §11's segments from the level's ghost
  // layers, with early termination from alpha_in; float32 NaN and infinities through the filter.
  for (const LitCase& lit : {LitCase{7, 0.5}, LitCase{16, 1.7}}) {
    SCOPED_TRACE(testing::Message() << "brick " << lit.brick);
    const auto specials = test::smooth_volume({29, 23, 19}, VoxelType::Float32, {1, 1, 1}, {0, 0, 0}, true);
    Scene scene = lod_scene(lit_scene(specials->info(), lit, true, true));
    scene.render.lod_pixel_ratio = 3;
    expect_lod_same_as_cpu(scene, *specials);
    scene.render.interpolation = Interpolation::Nearest;
    expect_lod_same_as_cpu(scene, *specials);
  }
}

// The whole-frame path (Vulkan renderer and compositor on one device) with levels: the CPU
// frame's samples and bricks at each level, the image within 1e-4.
TEST(VulkanBrickRenderer, LevelsOfDetailWholeFrameEqualsCpu) {
  const auto volume = test::smooth_volume({29, 23, 19}, VoxelType::UInt8);
  Scene scene = lod_scene(test::brick_perspective_scene(volume->info(), {-25, -40, 45}, 8));
  scene.render.tau = 0.9;
  scene.render.skip_opaque = false;  // the whole-frame path cannot skip opaque footprints
  const FrameSetup frame(scene, volume->info(), volume->default_window());
  const VolumePyramid pyramid(scene.volume, *volume, 2, frame.window);
  const BrickGrid grid(volume->info().dims, 8);
  const FrameLevels levels = frame_levels(pyramid, grid, true);
  CpuBrickRenderer cpu(2);
  CpuCompositor cpu_compositor;
  const auto vulkan = make_vulkan_brick_renderer(test::vulkan_context());
  const auto vulkan_compositor = make_vulkan_compositor(test::vulkan_context());
  const FrameOutput a = render_local_frame(frame, *volume, cpu, cpu_compositor, nullptr, {}, std::nullopt, &levels);
  const FrameOutput b =
      render_local_frame(frame, *volume, *vulkan, *vulkan_compositor, nullptr, {}, std::nullopt, &levels);
  EXPECT_EQ(b.stats.bricks_at_level, a.stats.bricks_at_level);
  ASSERT_EQ(a.stats.bricks_at_level.size(), 3u);
  EXPECT_GT(a.stats.bricks_at_level[2], 0);
  EXPECT_EQ(b.stats.samples + b.stats.samples_skipped, a.stats.samples + a.stats.samples_skipped);
  EXPECT_GT(a.stats.samples, 0u);
  EXPECT_LE(max_abs_difference(a.image, b.image), 1e-4);
}

// The whole frame on the device (Vulkan renderer and compositor) against the double-precision
// reference: the same samples, and the image within the unshaded contract's 1e-5 (float
// compositing on the device; the CPU caster's own bound against the reference is 1e-5 too).
double vulkan_frame_vs_reference(const Scene& scene, const VolumeSource& volume) {
  const FrameSetup frame(scene, volume.info(), volume.default_window());
  const ReferenceResult ref = render_reference(frame, volume);
  const auto vulkan = make_vulkan_brick_renderer(test::vulkan_context());
  const auto compositor = make_vulkan_compositor(test::vulkan_context());
  const FrameOutput out = render_local_frame(frame, volume, *vulkan, *compositor);
  EXPECT_EQ(out.stats.samples, ref.samples);
  EXPECT_GT(ref.samples, 0u);
  return max_abs_difference(out.image, ref.image);
}

TEST(VulkanBrickRenderer, ShadedFrameEqualsTheReference) {
  const auto volume = test::smooth_volume({37, 53, 29}, VoxelType::UInt8);
  Scene scene = test::perspective_scene(volume->info(), {-30, -45, 60});
  scene.shading.enabled = true;
  scene.render.skip_opaque = false;  // the whole-frame path takes every sample (vulkan_frame.h)
  for (const std::int64_t brick : {7, 16}) {
    scene.render.brick_size = brick;
    EXPECT_LE(vulkan_frame_vs_reference(scene, *volume), 1e-5) << "brick " << brick;
  }
}

TEST(VulkanBrickRenderer, PreintegratedFrameEqualsTheReference) {
  const auto volume = test::smooth_volume({37, 53, 29}, VoxelType::UInt16);
  Scene scene = test::perspective_scene(volume->info(), {-30, -45, 60});
  scene.render.preintegrated = true;
  scene.render.skip_opaque = false;
  for (const double step : {0.5, 1.7}) {
    scene.render.step = step;
    scene.render.brick_size = 16;
    EXPECT_LE(vulkan_frame_vs_reference(scene, *volume), 1e-5) << "step " << step;
  }
}

// contract §12: with jitter the shader's offset (bc_jitter, 32-bit halves) is the host's, so
// every brick takes the CPU caster's samples, and the frame equals the reference.
TEST(VulkanBrickRenderer, JitteredBricksTakeTheCpuSamples) {
  const auto volume = test::smooth_volume({29, 23, 19}, VoxelType::UInt16);
  Scene scene = test::brick_perspective_scene(volume->info(), {-25, -40, 45}, 8);
  scene.render.jitter = true;
  scene.render.jitter_seed = 4000000000u;
  expect_same_as_cpu(scene, *volume);
  scene.render.interpolation = Interpolation::Nearest;
  expect_same_as_cpu(scene, *volume);
  Scene ortho = test::brick_orthographic_scene(volume->info(), {0.6, -0.5, -0.62}, 45, 7);
  ortho.render.jitter = true;
  ortho.render.preintegrated = true;
  ortho.render.step = 1.7;
  expect_same_as_cpu(ortho, *volume);
}

TEST(VulkanBrickRenderer, JitteredFrameEqualsTheReference) {
  const auto volume = test::smooth_volume({37, 53, 29}, VoxelType::UInt8);
  Scene scene = test::perspective_scene(volume->info(), {-30, -45, 60});
  scene.render.jitter = true;
  scene.render.jitter_seed = 21;
  scene.render.skip_opaque = false;
  for (const std::int64_t brick : {7, 16}) {
    scene.render.brick_size = brick;
    EXPECT_LE(vulkan_frame_vs_reference(scene, *volume), 1e-5) << "brick " << brick;
  }
}

TEST(VulkanBrickRenderer, ResidentGradientsFollowTheSpacing) {
  // Same voxels, other spacing: the bricks' images stay resident between the frames, their
  // gradients (contract §10, divided by the spacing) must be made again.
  const auto a = test::smooth_volume({29, 23, 19}, VoxelType::UInt8);
  const auto b = test::smooth_volume({29, 23, 19}, VoxelType::UInt8, {0.5, 1, 2});
  Scene scene = test::perspective_scene(b->info(), {-30, -45, 60});
  scene.shading.enabled = true;
  scene.render.brick_size = 8;
  const FrameSetup frame_a(scene, a->info(), a->default_window()), frame_b(scene, b->info(), b->default_window());
  const auto reused = make_vulkan_brick_renderer(test::vulkan_context());
  const auto fresh = make_vulkan_brick_renderer(test::vulkan_context());
  CpuCompositor compositor;
  const FrameOutput first = render_local_frame(frame_a, *a, *reused, compositor);
  const FrameOutput second = render_local_frame(frame_b, *b, *reused, compositor);
  const FrameOutput expected = render_local_frame(frame_b, *b, *fresh, compositor);
  EXPECT_EQ(second.image.rgba, expected.image.rgba);
  EXPECT_GT(max_abs_difference(first.image, second.image), 0.01);  // the spacing does show
}

TEST(VulkanBrickRenderer, PreintegrationTableFollowsItsInputs) {
  // The device table is kept between frames with the same transfer function, dt / d_ref and
  // N; after a change of any, the next frame equals a fresh renderer's.
  const auto volume = test::smooth_volume({29, 23, 19}, VoxelType::UInt8);
  Scene scene = test::perspective_scene(volume->info(), {-30, -45, 60});
  scene.render.preintegrated = true;
  scene.render.preintegration_table = 32;
  scene.render.brick_size = 8;
  std::vector<Scene> series(4, scene);
  std::vector<TfPoint> points = scene.transfer_function.points();
  points.back().a = 0.5 * points.back().a + 0.25;
  series[1].transfer_function = TransferFunction(points);
  series[2] = series[1];
  series[2].render.step = 0.7;  // dt / d_ref
  series[3] = series[2];
  series[3].render.preintegration_table = 48;
  const auto kept = make_vulkan_brick_renderer(test::vulkan_context());
  CpuCompositor compositor;
  Image previous;
  for (std::size_t i = 0; i < series.size(); ++i) {
    const FrameSetup frame(series[i], volume->info(), volume->default_window());
    const FrameOutput a = render_local_frame(frame, *volume, *kept, compositor);
    const auto fresh = make_vulkan_brick_renderer(test::vulkan_context());
    const FrameOutput b = render_local_frame(frame, *volume, *fresh, compositor);
    EXPECT_EQ(a.image.rgba, b.image.rgba) << "frame " << i;
    if (i > 0) {
      EXPECT_GT(max_abs_difference(previous, a.image), 1e-4) << "frame " << i << " changes nothing";
    }
    previous = a.image;
  }
}

TEST(VulkanBrickRenderer, HardwareTrilinearWithShadingIsAnError) {
  const auto volume = test::smooth_volume({9, 9, 9}, VoxelType::UInt8);
  Scene scene = test::perspective_scene(volume->info(), {-30, -45, 60});
  scene.render.interpolation = Interpolation::TrilinearHardware;
  scene.shading.enabled = true;
  const FrameSetup frame(scene, volume->info(), volume->default_window());
  const auto vulkan = make_vulkan_brick_renderer(test::vulkan_context());
  EXPECT_THROW(vulkan->begin_frame(frame, BrickGrid(frame.volume.dims, frame.render.brick_size)), Error);
}

// contract §7.3: both casters skip empty macrocells by one rule (macrocells.h's ranges, test and
// run capacity; the same exact cell of each sample), so per brick they take and skip the same
// samples: perspective and orthographic, float specials, jitter, shading, an eye inside the
// volume, and early termination from alpha_in (a ray that alpha_in alone ends skips nothing).
TEST(VulkanBrickRenderer, SkipsTheSameEmptyMacrocellSamplesAsTheCpu) {
  const auto u8 = test::blobs_volume({65, 57, 49}, VoxelType::UInt8);
  const auto f32 = test::blobs_volume({65, 57, 49}, VoxelType::Float32);
  const auto i16 = test::blobs_volume({65, 57, 49}, VoxelType::Int16, {0.7, 1.3, 2.1}, {-5, 3, 1});
  auto sparse = [](const VolumeInfo& info, std::int64_t brick) {
    Scene s = test::perspective_scene(info, {-30, -45, 60}, 48, 40);
    s.transfer_function = test::high_values_only();
    s.render.brick_size = brick;
    return s;
  };
  std::vector<std::pair<Scene, const VolumeSource*>> cases;
  cases.emplace_back(sparse(u8->info(), 32), u8.get());
  cases.emplace_back(sparse(f32->info(), 16), f32.get());
  Scene ortho = test::orthographic_scene(i16->info(), {0.6, -0.5, -0.62}, 120, 48, 40);
  ortho.transfer_function = test::high_values_only();
  ortho.render.brick_size = 32;
  cases.emplace_back(ortho, i16.get());
  Scene lit = sparse(u8->info(), 16);
  lit.shading.enabled = true;
  lit.render.jitter = true;
  lit.render.jitter_seed = 5;
  cases.emplace_back(lit, u8.get());
  Scene inside = sparse(u8->info(), 32);
  inside.camera.eye = {20.3, 30.7, 25.1};
  inside.camera.fov_y = 100;
  cases.emplace_back(inside, u8.get());
  Scene terminating = sparse(u8->info(), 16);
  terminating.render.tau = 0.6;
  cases.emplace_back(terminating, u8.get());
  for (std::size_t i = 0; i < cases.size(); ++i) {
    SCOPED_TRACE("case " + std::to_string(i));
    const Comparison c = compare_bricks(cases[i].first, *cases[i].second);
    EXPECT_GT(c.cpu_skipped, 0u) << "the scene must have empty macrocells";
    EXPECT_EQ(c.vulkan_samples, c.cpu_samples);
    EXPECT_EQ(c.vulkan_skipped, c.cpu_skipped);
    EXPECT_EQ(c.brick_sample_mismatches, 0);
    EXPECT_LE(c.max_difference, 1e-4);
  }
}

TEST(VulkanBrickRenderer, RenderBeforeBeginFrameIsAnError) {
  const auto vulkan = make_vulkan_brick_renderer(test::vulkan_context());
  BrickData data;
  EXPECT_THROW(vulkan->render(data, BrickJob{}), Error);
}

}  // namespace
}  // namespace bc
