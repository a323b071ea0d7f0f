// contract §11 pre-integration in the renderers: the bricked CPU caster equals the double
// reference (the front sample p_{k-1} comes from the ceil(step) ghost layers), and at a large
// step it follows a narrow transfer-function peak that point sampling misses.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "agent/cpu/cpu_brick_renderer.h"
#include "agent/reference/reference_renderer.h"
#include "host/composite/cpu_compositor.h"
#include "host/frame/local_frame.h"
#include "host/volume/volume_source.h"
#include "tests/render/split_comparison.h"
#include "tests/render/test_scenes.h"

namespace bc {
namespace {

struct Case {
  std::int64_t brick;
  double step;
};

class PreintegratedSplit : public ::testing::TestWithParam<Case> {};

TEST_P(PreintegratedSplit, PerspectiveUint8EqualsTheReference) {
  const auto volume = test::smooth_volume({37, 53, 29}, VoxelType::UInt8);
  Scene scene = test::perspective_scene(volume->info(), {-30, -45, 60});
  scene.render.preintegrated = true;
  scene.render.brick_size = GetParam().brick;
  scene.render.step = GetParam().step;
  const double e = test::bricked_vs_reference(scene, *volume).max_error;
  std::printf("pre-integrated uint8, brick %lld, step %g: max error %.3g\n", (long long)GetParam().brick,
              GetParam().step, e);
  EXPECT_LE(e, 1e-5);
}

TEST_P(PreintegratedSplit, OrthographicAnisotropicUint16EqualsTheReference) {
  const auto volume = test::smooth_volume({37, 53, 29}, VoxelType::UInt16, {0.7, 1.3, 2.1}, {-5, 3, 1});
  Scene scene = test::orthographic_scene(volume->info(), {0.6, -0.5, -0.62}, 90);
  scene.render.preintegrated = true;
  scene.render.preintegration_table = 64;
  scene.render.brick_size = GetParam().brick;
  scene.render.step = GetParam().step;
  const double e = test::bricked_vs_reference(scene, *volume).max_error;
  std::printf("pre-integrated uint16 anisotropic, brick %lld, step %g: max error %.3g\n", (long long)GetParam().brick,
              GetParam().step, e);
  EXPECT_LE(e, 1e-5);
}

TEST_P(PreintegratedSplit, Float32WithNaNAndInfinitiesEyeInsideEqualsTheReference) {
  const auto volume = test::smooth_volume({37, 53, 29}, VoxelType::Float32, {1, 1, 1}, {0, 0, 0}, true);
  Scene scene = test::perspective_scene(volume->info(), {10.3, 20.7, 9.1});
  scene.camera.target = {30, 40, 20};
  scene.camera.fov_y = 100;
  scene.render.preintegrated = true;
  scene.render.brick_size = GetParam().brick;
  scene.render.step = GetParam().step;
  const test::SplitComparison c = test::bricked_vs_reference(scene, *volume);
  const double e = c.max_error;
  const Image& image = c.bricked;
  std::printf("pre-integrated float32 NaN/Inf, brick %lld, step %g: max error %.3g\n", (long long)GetParam().brick,
              GetParam().step, e);
  EXPECT_LE(e, 1e-5);
  for (const float v : image.rgba) ASSERT_FALSE(std::isnan(v));
}

TEST_P(PreintegratedSplit, ShadedAndNearestEqualTheReference) {
  const auto volume = test::smooth_volume({37, 53, 29}, VoxelType::UInt8);
  Scene scene = test::perspective_scene(volume->info(), {-30, -45, 60});
  scene.render.preintegrated = true;
  scene.shading.enabled = true;
  scene.render.brick_size = GetParam().brick;
  scene.render.step = GetParam().step;
  const double shaded = test::bricked_vs_reference(scene, *volume).max_error;
  scene.render.interpolation = Interpolation::Nearest;
  const double nearest = test::bricked_vs_reference(scene, *volume).max_error;
  std::printf("pre-integrated + shaded, brick %lld, step %g: max error %.3g (nearest %.3g)\n",
              (long long)GetParam().brick, GetParam().step, shaded, nearest);
  EXPECT_LE(shaded, 1e-5);
  EXPECT_LE(nearest, 1e-5);
}

INSTANTIATE_TEST_SUITE_P(Bricks, PreintegratedSplit,
                         ::testing::Values(Case{7, 0.5}, Case{7, 2}, Case{64, 0.5}, Case{64, 2}), [](const auto& info) {
                           std::string step = std::to_string(info.param.step);
                           step = step.substr(0, step.find_last_not_of('0') + 1);
                           for (char& c : step)
                             if (c == '.') c = '_';
                           return "brick" + std::to_string(info.param.brick) + "_step" + step;
                         });

TEST(Preintegration, NonIntegerStepReadsCeilStepGhostLayers) {
  // Step 3.3 on 5-cell bricks: p_{k-1} lies up to 4 layers outside the brick. The bound is
  // looser than 1e-5: a table entry changes by up to ~0.4 from one node to the next across the
  // test TF's jump at s = 0.55 at this step, so the lookup's slope (N-1) x 0.4 multiplies the
  // ~1e-7 float error of the caster's scalars: measured 8.6e-6 (uint8) and 9.5e-6 (float32) here,
  // 1.6e-5 with the eye inside the float32 volume.
  for (const VoxelType type : {VoxelType::UInt8, VoxelType::Float32}) {
    const auto volume = test::smooth_volume({37, 53, 29}, type, {1, 1, 1}, {0, 0, 0}, type == VoxelType::Float32);
    Scene scene = test::perspective_scene(volume->info(), {-30, -45, 60});
    scene.render.preintegrated = true;
    scene.render.brick_size = 5;
    scene.render.step = 3.3;
    const FrameSetup frame(scene, volume->info(), volume->default_window());
    ASSERT_EQ(frame.ghost, 4);
    const double e = test::bricked_vs_reference(scene, *volume).max_error;
    std::printf("pre-integrated %s, brick 5, step 3.3: max error %.3g\n", std::string(to_string(type)).c_str(), e);
    EXPECT_LE(e, 3e-5);
  }
}

TEST(Preintegration, ARendererReusedAcrossFramesRebuildsTheTableWhenItsInputsChange) {
  // The CPU caster keeps the table between frames with the same transfer function, dt and N;
  // any change must give the image a fresh renderer gives.
  const auto volume = test::smooth_volume({37, 53, 29}, VoxelType::UInt8);
  Scene scene = test::perspective_scene(volume->info(), {-30, -45, 60});
  scene.render.preintegrated = true;
  scene.render.brick_size = 16;
  auto render_with = [&](CpuBrickRenderer& r, const Scene& s) {
    CpuCompositor compositor;
    return render_local_frame(FrameSetup(s, volume->info(), volume->default_window()), *volume, r, compositor).image;
  };
  CpuBrickRenderer reused(2);
  const Image first = render_with(reused, scene);
  std::vector<Scene> changes(4, scene);
  changes[0].transfer_function = TransferFunction({{0, 0, 0, 0, 0}, {1, 1, 0.5, 0.2, 0.4}});
  changes[1].render.step = 0.75;
  changes[2].render.preintegration_table = 32;
  changes[3].render.reference_distance = 2;
  for (std::size_t i = 0; i < changes.size(); ++i) {
    CpuBrickRenderer fresh(2);
    const Image want = render_with(fresh, changes[i]);
    EXPECT_EQ(max_abs_difference(render_with(reused, changes[i]), want), 0.0) << "change " << i;
    EXPECT_GT(max_abs_difference(want, first), 1e-3) << "change " << i << " must change the image";
    EXPECT_EQ(max_abs_difference(render_with(reused, scene), first), 0.0) << "back from change " << i;
  }
}

// f = distance from the centre over 40 voxels: rays cross its level sets monotonically (but at
// the silhouette), the setting pre-integration is made for.
std::unique_ptr<VolumeSource> distance_volume() {
  VolumeInfo info;
  info.dims = {64, 64, 64};
  info.type = VoxelType::UInt16;
  std::vector<std::byte> bytes(std::size_t(info.point_count()) * 2);
  std::size_t n = 0;
  for (int k = 0; k < 64; ++k)
    for (int j = 0; j < 64; ++j)
      for (int i = 0; i < 64; ++i, ++n) {
        const double r = std::sqrt(std::pow(i - 31.5, 2) + std::pow(j - 31.5, 2) + std::pow(k - 31.5, 2)) / 40.0;
        const auto v = static_cast<std::uint16_t>(std::lround(65535 * std::min(1.0, r)));
        std::memcpy(&bytes[2 * n], &v, 2);
      }
  return std::make_unique<MemoryVolumeSource>(info, std::move(bytes), "distance");
}

TEST(Preintegration, FollowsANarrowPeakThatPointSamplingMissesAtStepTwo) {
  // scenes/ml256.json's opacity peak (0.6 at s = 0.502, zero 0.04 either side) alone: at step 2
  // the scalar moves 0.05 a sample, so point samples straddle the peak; the table integrates it.
  // Error of the bricked CPU caster at step 2 against the point-sampled reference at step 1/8.
  const auto volume = distance_volume();
  Scene scene = test::perspective_scene(volume->info(), {-70, -100, 120}, 64, 64);
  scene.transfer_function = TransferFunction({{0.0, 0.0, 0.0, 0.0, 0.0},
                                              {0.4627450980392157, 0.2, 0.8, 0.3, 0.0},
                                              {0.5019607843137255, 1.0, 0.9, 0.2, 0.6},
                                              {0.5411764705882353, 0.9, 0.4, 0.1, 0.0},
                                              {1.0, 0.0, 0.0, 0.0, 0.0}});
  scene.render.brick_size = 16;
  const ValueRange window = volume->default_window();
  scene.render.step = 0.125;
  const ReferenceResult truth = render_reference(FrameSetup(scene, volume->info(), window), *volume);
  auto cpu = [&](bool preintegrated) {
    Scene s = scene;
    s.render.step = 2;
    s.render.preintegrated = preintegrated;
    CpuBrickRenderer renderer(2);
    CpuCompositor compositor;
    return render_local_frame(FrameSetup(s, volume->info(), window), *volume, renderer, compositor).image;
  };
  auto rmse = [](const Image& a, const Image& b) {
    double sum = 0;
    for (std::size_t i = 0; i < a.rgba.size(); ++i) sum += std::pow(double(a.rgba[i]) - b.rgba[i], 2);
    return std::sqrt(sum / double(a.rgba.size()));
  };
  const Image point = cpu(false), preint = cpu(true);
  const double point_max = max_abs_difference(point, truth.image), preint_max = max_abs_difference(preint, truth.image);
  const double point_rmse = rmse(point, truth.image), preint_rmse = rmse(preint, truth.image);
  std::printf("step 2 against step 1/8: point sampling max %.4f rmse %.5f; pre-integrated max %.4f rmse %.5f\n",
              point_max, point_rmse, preint_max, preint_rmse);
  EXPECT_GT(point_rmse, 0.005) << "the scene must be one where point sampling misses the peak";
  // Measured about 8x and 13x lower; a quarter leaves room.
  EXPECT_LT(preint_rmse, 0.25 * point_rmse);
  EXPECT_LT(preint_max, 0.25 * point_max);
}

}  // namespace
}  // namespace bc
