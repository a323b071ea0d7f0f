// contract §4: splitting the volume changes nothing but rounding. The CPU brick caster composited
// in obstacle-flag order equals the double-precision reference to 1e-5 (rgba32f, tau = 1).
#include <gtest/gtest.h>

#include <cmath>

#include "agent/cpu/cpu_brick_renderer.h"
#include "agent/reference/reference_renderer.h"
#include "host/composite/cpu_compositor.h"
#include "host/frame/local_frame.h"
#include "host/render/grid_ray.h"
#include "tests/render/split_comparison.h"
#include "tests/render/test_scenes.h"

namespace bc {
namespace {

class BrickSizes : public ::testing::TestWithParam<std::int64_t> {};

TEST_P(BrickSizes, PerspectiveOnDimsBricksDoNotDivide) {
  const auto volume = test::smooth_volume({37, 53, 29}, VoxelType::UInt8);
  Scene scene = test::perspective_scene(volume->info(), {-30, -45, 60});
  scene.render.brick_size = GetParam();
  EXPECT_LE(test::bricked_vs_reference(scene, *volume).max_error, 1e-5);
}

TEST_P(BrickSizes, OrthographicWithAnisotropicSpacing) {
  const auto volume = test::smooth_volume({37, 53, 29}, VoxelType::UInt16, {0.7, 1.3, 2.1}, {-5, 3, 1});
  Scene scene = test::orthographic_scene(volume->info(), {0.6, -0.5, -0.62}, 90);
  scene.render.brick_size = GetParam();
  EXPECT_LE(test::bricked_vs_reference(scene, *volume).max_error, 1e-5);
}

TEST_P(BrickSizes, EyeInsideTheVolume) {
  const auto volume = test::smooth_volume({37, 53, 29}, VoxelType::Float32);
  Scene scene = test::perspective_scene(volume->info(), {10.3, 20.7, 9.1});
  scene.camera.target = {30, 40, 20};
  scene.camera.fov_y = 100;
  scene.render.brick_size = GetParam();
  EXPECT_LE(test::bricked_vs_reference(scene, *volume).max_error, 1e-5);
}

INSTANTIATE_TEST_SUITE_P(Split, BrickSizes, ::testing::Values(1, 7, 16, 64));

TEST(BrickedMatchesReference, EyeExactlyOnABrickCorner) {
  const auto volume = test::smooth_volume({33, 33, 33}, VoxelType::UInt8);
  Scene scene = test::perspective_scene(volume->info(), {16, 16, 16});
  scene.camera.target = {30, 25, 3};
  scene.camera.fov_y = 120;
  scene.render.brick_size = 8;
  EXPECT_LE(test::bricked_vs_reference(scene, *volume).max_error, 1e-5);
}

// Rays whose grid origin lies on a brick face (one axis across the ray a multiple of the brick
// size) or on a brick edge (both), counted over the image; `along` is the ray's axis.
struct FaceRays {
  int on_face_only = 0, on_edge = 0;
};
FaceRays rays_on_brick_faces(const FrameSetup& frame, int along, double brick) {
  FaceRays out;
  for (int y = 0; y < frame.image.height; ++y)
    for (int x = 0; x < frame.image.width; ++x) {
      const GridRay r = to_grid(frame.rays.ray(x, y), frame.volume);
      int on = 0;
      for (int a = 0; a < 3; ++a)
        if (a != along && r.o[a] == brick * std::round(r.o[a] / brick)) ++on;
      out.on_face_only += on == 1;
      out.on_edge += on == 2;
    }
  return out;
}

TEST(BrickedMatchesReference, OrthographicDownAnAxisWithRaysOnBrickFaces) {
  // 33^3 points, bricks of 8 cells, 32x32 pixels over a height of 32: pixel centres 1 apart.
  // contract §3 puts them at half-integers from the camera, so the camera sits half a pixel off
  // the volume's centre (16.5 across the ray): rays at the integers 1..32 across the view,
  // exactly (every term is a short binary fraction), i.e. on the faces 8, 16, 24 between
  // bricks and 32 = dims - 1, the last brick's closed face; samples land on z planes too.
  const auto volume = test::smooth_volume({33, 33, 33}, VoxelType::UInt8);
  for (const glm::dvec3 dir : {glm::dvec3(0, 0, 1), glm::dvec3(0, 0, -1), glm::dvec3(1, 0, 0), glm::dvec3(0, -1, 0)}) {
    SCOPED_TRACE(testing::Message() << "direction " << dir.x << "," << dir.y << "," << dir.z);
    const int along = dir.x != 0 ? 0 : dir.y != 0 ? 1 : 2;
    Scene scene = test::orthographic_scene(volume->info(), dir, 32, 32, 32);
    for (int a = 0; a < 3; ++a)
      if (a != along) scene.camera.target[a] += 0.5;
    scene.camera.eye = scene.camera.target - dir * 20.0;
    scene.render.brick_size = 8;
    scene.render.step = 1;
    const FrameSetup frame(scene, volume->info(), volume->default_window());
    // Of the 32 positions 1..32 on each axis across, 4 (8, 16, 24, 32) are brick faces:
    // 4 x 4 rays on edges, 2 x 4 x 28 on one face only.
    const FaceRays faces = rays_on_brick_faces(frame, along, 8);
    EXPECT_EQ(faces.on_edge, 16);
    EXPECT_EQ(faces.on_face_only, 224);
    const test::SplitComparison c = test::bricked_vs_reference(scene, *volume);
    EXPECT_LE(c.max_error, 1e-5);
    EXPECT_GT(c.stats.samples, 0u);
  }
}

TEST(BrickedMatchesReference, OpacityExponentsOtherThanOneAndAHalfTakeTheFastPathWithinTheBound) {
  // Steps 0.25, 0.3 and 2 (exponents 1/4, 0.3, 2): the caster's vectorised log/exp
  // (agent/cpu/simd_math.h) instead of expm1/log1p per sample.
  const auto u8 = test::smooth_volume({37, 53, 29}, VoxelType::UInt8);
  const auto f32 = test::smooth_volume({37, 53, 29}, VoxelType::Float32, {1, 1, 1}, {0, 0, 0}, true);
  for (const VolumeSource* volume : {u8.get(), f32.get()})
    for (const double step : {0.25, 0.3, 2.0})
      for (const std::int64_t brick : {7, 64}) {
        Scene scene = test::perspective_scene(volume->info(), {-30, -45, 60});
        scene.render.step = step;
        scene.render.brick_size = brick;
        EXPECT_LE(test::bricked_vs_reference(scene, *volume).max_error, 1e-5) << "step " << step << " brick " << brick;
      }
}

TEST(EarlyTermination, ErrorOnEveryChannelIsAtMostOneMinusTau) {
  const auto volume = test::smooth_volume({37, 53, 29}, VoxelType::UInt8);
  Scene scene = test::perspective_scene(volume->info(), {-30, -45, 60});
  scene.render.brick_size = 16;
  const FrameSetup exact(scene, volume->info(), volume->default_window());
  CpuBrickRenderer renderer(2);
  CpuCompositor compositor;
  const FrameOutput full = render_local_frame(exact, *volume, renderer, compositor);
  const ReferenceResult ref_full = render_reference(exact, *volume);
  for (const double tau : {0.99, 0.9, 0.6}) {
    scene.render.tau = tau;
    const FrameSetup frame(scene, volume->info(), volume->default_window());
    const FrameOutput cut = render_local_frame(frame, *volume, renderer, compositor);
    EXPECT_LE(max_abs_difference(cut.image, full.image), 1 - tau + 1e-6) << "tau " << tau;
    EXPECT_LT(cut.stats.samples, full.stats.samples) << "tau " << tau << " must save samples";
    const ReferenceResult ref_cut = render_reference(frame, *volume);
    EXPECT_LE(max_abs_difference(ref_cut.image, ref_full.image), 1 - tau + 1e-6) << "reference, tau " << tau;
  }
}

}  // namespace
}  // namespace bc
