// contract §10 gradient shading: the bricked CPU caster (float, grid-point gradients from the
// ghost layer) against the double-precision reference, and what shading must and must not do.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include "agent/cpu/cpu_brick_renderer.h"
#include "agent/reference/reference_renderer.h"
#include "host/composite/cpu_compositor.h"
#include "host/frame/local_frame.h"
#include "host/volume/volume_source.h"
#include "host/volume/volume_spec.h"
#include "tests/render/split_comparison.h"
#include "tests/render/test_scenes.h"

namespace bc {
namespace {

Scene shaded(Scene s) {
  s.shading.enabled = true;
  return s;
}

// The bound: the reference works in double, the caster in float. Integer voxels give exact
// float grid-point gradients; positions (float, relative to the brick) and the trilinear
// weights carry ~1e-7 relative rounding, and the direction n = g/|g| amplifies a gradient's
// error by |corner gradients| / |g| where the interpolated gradient nearly cancels, which is
// rare on these fields. Measured max over every case below: 2e-6 (Marschner-Lobb, 64-cell brick), else <= 6e-7;
// held to the unshaded renderers' 1e-5, far below any shading effect (> 0.05, ChangesTheImage).
constexpr double kShadedBound = 1e-5;

class ShadedBrickSizes : public ::testing::TestWithParam<std::int64_t> {};

TEST_P(ShadedBrickSizes, PerspectiveUint8EqualsTheReference) {
  const auto volume = test::smooth_volume({37, 53, 29}, VoxelType::UInt8);
  Scene scene = shaded(test::perspective_scene(volume->info(), {-30, -45, 60}));
  scene.render.brick_size = GetParam();
  const double e = test::bricked_vs_reference(scene, *volume).max_error;
  std::printf("shaded uint8 perspective, brick %lld: max error %.3g\n", (long long)GetParam(), e);
  EXPECT_LE(e, kShadedBound);
}

TEST_P(ShadedBrickSizes, OrthographicAnisotropicUint16EqualsTheReference) {
  const auto volume = test::smooth_volume({37, 53, 29}, VoxelType::UInt16, {0.7, 1.3, 2.1}, {-5, 3, 1});
  Scene scene = shaded(test::orthographic_scene(volume->info(), {0.6, -0.5, -0.62}, 90));
  scene.render.brick_size = GetParam();
  scene.render.step = 0.25;
  const double e = test::bricked_vs_reference(scene, *volume).max_error;
  std::printf("shaded uint16 orthographic anisotropic step 0.25, brick %lld: max error %.3g\n", (long long)GetParam(),
              e);
  EXPECT_LE(e, kShadedBound);
}

TEST_P(ShadedBrickSizes, Float32WithNaNAndInfinitiesEqualsTheReferenceWithoutNaN) {
  const auto volume = test::smooth_volume({37, 53, 29}, VoxelType::Float32, {1, 1, 1}, {0, 0, 0}, true);
  Scene scene = shaded(test::perspective_scene(volume->info(), {10.3, 20.7, 9.1}));
  scene.camera.target = {30, 40, 20};
  scene.camera.fov_y = 100;
  scene.render.brick_size = GetParam();
  const test::SplitComparison c = test::bricked_vs_reference(scene, *volume);
  std::printf("shaded float32 with NaN/Inf, eye inside, brick %lld: max error %.3g\n", (long long)GetParam(),
              c.max_error);
  EXPECT_LE(c.max_error, kShadedBound);
  for (const float v : c.bricked.rgba) ASSERT_FALSE(std::isnan(v)) << "a NaN neighbour leaked into the image";
  for (const float v : c.reference.rgba) ASSERT_FALSE(std::isnan(v)) << "a NaN neighbour leaked into the reference";
}

TEST_P(ShadedBrickSizes, NearestEqualsTheReference) {
  const auto volume = test::smooth_volume({37, 53, 29}, VoxelType::UInt8);
  Scene scene = shaded(test::perspective_scene(volume->info(), {-30, -45, 60}));
  scene.render.interpolation = Interpolation::Nearest;
  scene.render.brick_size = GetParam();
  const double e = test::bricked_vs_reference(scene, *volume).max_error;
  std::printf("shaded nearest, brick %lld: max error %.3g\n", (long long)GetParam(), e);
  EXPECT_LE(e, kShadedBound);
}

TEST_P(ShadedBrickSizes, MarschnerLobbEqualsTheReference) {
  // Its near-flat regions are where a float gradient's direction is least certain.
  VolumeSpec spec;
  spec.kind = VolumeSpec::Kind::Procedural;
  spec.procedural = "marschner-lobb";
  spec.dims = {41, 41, 41};
  spec.type = VoxelType::UInt8;
  const auto volume = open_volume(spec);
  Scene scene = shaded(test::orthographic_scene(volume->info(), {-1, -1, -1}, 70));
  scene.render.brick_size = GetParam();
  const double e = test::bricked_vs_reference(scene, *volume).max_error;
  std::printf("shaded marschner-lobb 41^3, brick %lld: max error %.3g\n", (long long)GetParam(), e);
  EXPECT_LE(e, kShadedBound);
}

INSTANTIATE_TEST_SUITE_P(Split, ShadedBrickSizes, ::testing::Values(1, 7, 16, 64));

TEST(Shading, ChangesTheImage) {
  const auto volume = test::smooth_volume({37, 53, 29}, VoxelType::UInt8);
  Scene scene = test::perspective_scene(volume->info(), {-30, -45, 60});
  scene.render.brick_size = 16;
  const FrameSetup plain(scene, volume->info(), volume->default_window());
  const FrameSetup lit(shaded(scene), volume->info(), volume->default_window());
  CpuBrickRenderer renderer(2);
  CpuCompositor compositor;
  const FrameOutput a = render_local_frame(plain, *volume, renderer, compositor);
  const FrameOutput b = render_local_frame(lit, *volume, renderer, compositor);
  EXPECT_GT(max_abs_difference(a.image, b.image), 0.05);
  const ReferenceResult ra = render_reference(plain, *volume), rb = render_reference(lit, *volume);
  EXPECT_GT(max_abs_difference(ra.image, rb.image), 0.05);
  // Opacity is unchanged by shading (contract §10).
  double alpha_diff = 0;
  for (std::size_t i = 3; i < a.image.rgba.size(); i += 4)
    alpha_diff = std::max(alpha_diff, double(std::abs(a.image.rgba[i] - b.image.rgba[i])));
  EXPECT_LE(alpha_diff, 1e-6);
}

TEST(Shading, ZeroGradientLeavesTheUnshadedColour) {
  // A constant volume has zero gradient everywhere: shading on equals shading off, exactly
  // in the reference, and the CPU caster agrees.
  VolumeInfo info;
  info.dims = {20, 24, 18};
  info.type = VoxelType::UInt8;
  std::vector<std::byte> bytes(std::size_t(info.point_count()), std::byte{150});
  MemoryVolumeSource volume(info, std::move(bytes), "constant");
  Scene scene = test::perspective_scene(info, {-30, -35, 40});
  scene.window = std::array<double, 2>{0, 255};
  scene.render.brick_size = 7;
  // Weights that would change every colour if applied.
  scene.shading.ambient = 0.1;
  scene.shading.specular = 0.9;
  const FrameSetup plain(scene, info, volume.default_window());
  const FrameSetup lit(shaded(scene), info, volume.default_window());
  EXPECT_EQ(max_abs_difference(render_reference(plain, volume).image, render_reference(lit, volume).image), 0.0);
  CpuBrickRenderer renderer(2);
  CpuCompositor compositor;
  const FrameOutput a = render_local_frame(plain, volume, renderer, compositor);
  const FrameOutput b = render_local_frame(lit, volume, renderer, compositor);
  EXPECT_EQ(max_abs_difference(a.image, b.image), 0.0);
  EXPECT_GT(a.image.rgba[4 * (16 * 40 + 20) + 3], 0.1) << "the test must look at a visible volume";
}

TEST(Shading, NaNNeighboursGiveNoNaN) {
  // Every other voxel NaN: most samples are transparent, every gradient difference at a lit
  // sample involves NaN neighbours (0 by contract §10); nothing may turn NaN.
  VolumeInfo info;
  info.dims = {16, 16, 16};
  info.type = VoxelType::Float32;
  std::vector<float> values(std::size_t(info.point_count()));
  for (std::size_t n = 0; n < values.size(); ++n)
    values[n] = n % 7 == 3 ? std::numeric_limits<float>::quiet_NaN() : float(n % 5) * 0.2f;
  std::vector<std::byte> bytes(values.size() * 4);
  std::memcpy(bytes.data(), values.data(), bytes.size());
  MemoryVolumeSource volume(info, std::move(bytes), "nan-heavy");
  Scene scene = shaded(test::perspective_scene(info, {-20, -25, 30}));
  scene.render.brick_size = 5;
  const test::SplitComparison c = test::bricked_vs_reference(scene, volume);
  for (const float v : c.bricked.rgba) ASSERT_FALSE(std::isnan(v));
  for (const float v : c.reference.rgba) ASSERT_FALSE(std::isnan(v));
  EXPECT_LE(c.max_error, kShadedBound);
}

}  // namespace
}  // namespace bc
