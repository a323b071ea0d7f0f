// The CPU caster's two SIMD paths (agent/cpu/march_avx2.h): on a CPU with AVX2 the 8-wide march
// takes the 4-wide SSE2 march's samples and gives its image within 1e-5 (it fuses the lerps'
// multiply-adds), for every voxel type, each
// opacity correction, each way of finding the transfer function's segment, with macrocell
// skipping (contract §7.3) and early termination. Each path also equals the reference (the split
// tests, tests/render/split_comparison.h, run both).
#include <gtest/gtest.h>

#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

#include "agent/cpu/cpu_brick_renderer.h"
#include "host/composite/cpu_compositor.h"
#include "host/error.h"
#include "host/frame/local_frame.h"
#include "tests/render/split_comparison.h"
#include "tests/render/test_scenes.h"

namespace bc {
namespace {

FrameOutput render_with(const Scene& scene, const VolumeSource& volume, CpuSimd simd,
                        std::optional<ValueRange> window = std::nullopt) {
  const FrameSetup frame(scene, volume.info(), window ? *window : volume.default_window());
  CpuBrickRenderer renderer(2, simd);
  CpuCompositor compositor;
  return render_local_frame(frame, volume, renderer, compositor);
}

// The default path (AVX2 here) against the forced SSE2 path: the same counts, images within the
// split tests' bound (contract §4).
void expect_paths_agree(const Scene& scene, const VolumeSource& volume,
                        std::optional<ValueRange> window = std::nullopt) {
  const FrameOutput avx2 = render_with(scene, volume, CpuSimd::Auto, window);
  const FrameOutput sse2 = render_with(scene, volume, CpuSimd::Sse2, window);
  EXPECT_LE(max_abs_difference(avx2.image, sse2.image), 1e-5) << "the paths' images differ";
  EXPECT_EQ(avx2.stats.samples, sse2.stats.samples);
  EXPECT_EQ(avx2.stats.samples_skipped, sse2.stats.samples_skipped);
  EXPECT_GT(avx2.stats.samples, 0u);
}

bool have_avx2() { return CpuBrickRenderer(1).avx2(); }

// n points with rising s and an opacity that goes up and down (n - 1 segments between them).
TransferFunction many_points(int n) {
  std::vector<TfPoint> points;
  for (int i = 0; i < n; ++i) {
    const double s = double(i) / (n - 1);
    points.push_back({s, 0.5 + 0.5 * (i % 3 == 0), 0.3 + 0.02 * i / n, 1.0 - s, 0.02 + 0.3 * (i % 4) / 3.0});
  }
  return TransferFunction(points);
}

TEST(CpuSimdPaths, Avx2GivesTheSse2ImageAndSamplesForEveryVoxelTypeAndOpacityCorrection) {
  if (!have_avx2()) GTEST_SKIP() << "no AVX2 on this CPU: the SSE2 path alone runs";
  for (const VoxelType type : {VoxelType::UInt8, VoxelType::UInt16, VoxelType::Int16, VoxelType::Float32}) {
    const auto volume = test::smooth_volume({37, 53, 29}, type, {1, 1, 1}, {0, 0, 0}, type == VoxelType::Float32);
    // Steps 0.5 and 1 (exponents 1/2 and 1), 0.3 (the table), 30 (too curved for it: log and exp).
    for (const double step : {0.5, 1.0, 0.3, 30.0})
      for (const double tau : {1.0, 0.9}) {
        SCOPED_TRACE(testing::Message() << "type " << int(type) << " step " << step << " tau " << tau);
        Scene scene = test::perspective_scene(volume->info(), {-30, -45, 60}, 45, 37);
        scene.render.step = step;
        scene.render.tau = tau;
        scene.render.brick_size = 16;
        expect_paths_agree(scene, *volume);
      }
  }
}

TEST(CpuSimdPaths, Avx2GivesTheSse2ImageForTransferFunctionsOfFewAndManyPoints) {
  if (!have_avx2()) GTEST_SKIP() << "no AVX2 on this CPU: the SSE2 path alone runs";
  const auto volume = test::smooth_volume({37, 53, 29}, VoxelType::UInt16, {0.7, 1.3, 2.1}, {-5, 3, 1});
  // 1 and 7 points: segments in registers; 12: counted, then gathered; 40: searched per lane.
  for (const int points : {1, 7, 12, 40}) {
    SCOPED_TRACE(testing::Message() << points << " points");
    Scene scene = test::orthographic_scene(volume->info(), {0.6, -0.5, -0.62}, 90, 43, 38);
    scene.transfer_function = points == 1 ? TransferFunction({{0.4, 1, 0.5, 0.2, 0.05}}) : many_points(points);
    scene.render.brick_size = 32;
    expect_paths_agree(scene, *volume);
  }
  // Repeated points (right-continuous, contract §2) and a flat window (lo == hi).
  Scene scene = test::perspective_scene(volume->info(), {-30, -45, 60}, 45, 37);
  scene.transfer_function = TransferFunction(
      {{0.2, 0.1, 0.2, 0.3, 0.0}, {0.5, 1, 0, 0, 0.2}, {0.5, 0, 1, 0, 0.6}, {0.5, 0, 0, 1, 0.1}, {0.9, 1, 1, 1, 0.3}});
  expect_paths_agree(scene, *volume);
  expect_paths_agree(scene, *volume, ValueRange{30000, 30000});
}

TEST(CpuSimdPaths, Avx2GivesTheSse2ImageWithMacrocellSkippingEarlyTerminationAndAnEyeInside) {
  if (!have_avx2()) GTEST_SKIP() << "no AVX2 on this CPU: the SSE2 path alone runs";
  for (const VoxelType type : {VoxelType::UInt8, VoxelType::Float32}) {
    const auto volume = test::blobs_volume({65, 57, 49}, type);
    for (const double tau : {1.0, 0.95}) {
      SCOPED_TRACE(testing::Message() << "type " << int(type) << " tau " << tau);
      Scene scene = test::perspective_scene(volume->info(), {-30, -45, 60}, 61, 40);
      scene.transfer_function = test::high_values_only();
      scene.render.brick_size = 32;
      scene.render.tau = tau;
      expect_paths_agree(scene, *volume);
      const FrameOutput avx2 = render_with(scene, *volume, CpuSimd::Auto);
      EXPECT_GT(avx2.stats.samples_skipped, 0u) << "the scene must have empty macrocells";
      scene.camera.eye = {20.3, 30.7, 25.1};
      scene.camera.fov_y = 100;
      expect_paths_agree(scene, *volume);
    }
  }
}

TEST(CpuSimdPaths, EnvironmentSse2ForcesTheSse2PathAndAnUnknownValueIsAnError) {
  const bool avx2 = have_avx2();
  EXPECT_FALSE(CpuBrickRenderer(1, CpuSimd::Sse2).avx2());
  EXPECT_NE(CpuBrickRenderer(1, CpuSimd::Sse2).device().find("sse2"), std::string::npos);
  ASSERT_EQ(setenv("BRICKCAST_CPU_SIMD", "sse2", 1), 0);
  EXPECT_FALSE(CpuBrickRenderer(1).avx2());
  ASSERT_EQ(setenv("BRICKCAST_CPU_SIMD", "avx2", 1), 0);
  EXPECT_EQ(CpuBrickRenderer(1).avx2(), avx2);
  ASSERT_EQ(setenv("BRICKCAST_CPU_SIMD", "avx512", 1), 0);
  try {
    CpuBrickRenderer renderer(1);
    ADD_FAILURE() << "an unknown BRICKCAST_CPU_SIMD must be refused";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("BRICKCAST_CPU_SIMD"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("avx512"), std::string::npos) << e.what();
  }
  ASSERT_EQ(unsetenv("BRICKCAST_CPU_SIMD"), 0);
  EXPECT_EQ(CpuBrickRenderer(1).avx2(), avx2);
}

}  // namespace
}  // namespace bc
