// "Samples saved" is counted against samples_in_domain: it must be exactly what a render with
// nothing skipped and no early termination takes, and more than a render that terminates early.
#include <gtest/gtest.h>

#include "agent/reference/reference_renderer.h"
#include "host/render/domain_samples.h"
#include "tests/render/test_scenes.h"

namespace bc {
namespace {

TEST(DomainSamples, EqualTheReferenceSampleCountWithoutEarlyTermination) {
  const auto volume = test::smooth_volume({37, 53, 29}, VoxelType::UInt8, {1.0, 0.7, 1.3});
  const VolumeInfo& v = volume->info();
  for (const Scene& scene : {test::perspective_scene(v, {-30, -35, 40}), test::perspective_scene(v, {18, 20, 14}),
                             test::orthographic_scene(v, {1, 1, 1}, 80), test::orthographic_scene(v, {0, 0, -1}, 60)}) {
    Scene s = scene;
    s.render.tau = 1;
    const FrameSetup frame(s, v, volume->default_window());
    const std::int64_t in_domain = samples_in_domain(frame);
    EXPECT_GT(in_domain, 0);
    EXPECT_EQ(in_domain, std::int64_t(render_reference(frame, *volume).samples));
  }
}

TEST(DomainSamples, EqualACountMadeByHandForAxisAlignedOrthographicRays) {
  // Both counts above come from owned_samples; this one from contract §3-4 alone. Dims 37 x 53 x 29,
  // spacing (1, 0.7, 1.3): D = [0, 36] x [0, 36.4] x [0, 36.4]; dt = 0.5 * 0.7 = 0.35.
  const auto volume = test::smooth_volume({37, 53, 29}, VoxelType::UInt8, {1.0, 0.7, 1.3});
  Scene s = test::orthographic_scene(volume->info(), {0, 0, 1}, 64, 8, 8);
  // Looking down +z with up = -y: right = +x, up' = -y. 8 x 8 pixels over a height of 64 put
  // the ray origins 8 apart at eye + (-28, -20, ..., 28) on x and on y: with the eye at
  // (18, 18), at -10, -2, 6, 14, 22, 30, 38, 46, of which 6, 14, 22 and 30 lie in D on both
  // axes: 16 rays.
  s.camera.eye = {18, 18, -10.1};
  s.camera.target = {18, 18, 0};
  s.camera.up = {0, -1, 0};
  s.render.tau = 1;
  // Each ray: z_k = -10.1 + 0.35 k in [0, 36.4] for k = 29 (0.05) .. 132 (36.1), k = 28 and 133
  // falling 0.3 and 0.05 outside: 104 samples.
  const std::int64_t by_hand = 16 * 104;
  const FrameSetup frame(s, volume->info(), volume->default_window());
  EXPECT_EQ(samples_in_domain(frame), by_hand);
  EXPECT_EQ(std::int64_t(render_reference(frame, *volume).samples), by_hand);
}

TEST(DomainSamples, ExceedTheSamplesOfAnEarlyTerminatingRender) {
  const auto volume = test::smooth_volume({37, 53, 29}, VoxelType::UInt8);
  Scene s = test::perspective_scene(volume->info(), {-30, -35, 40});
  s.render.tau = 0.5;
  s.transfer_function = TransferFunction({{0, 1, 1, 1, 1}, {1, 1, 1, 1, 1}});  // every sample opaque: rays stop at once
  const FrameSetup frame(s, volume->info(), volume->default_window());
  EXPECT_LT(std::int64_t(render_reference(frame, *volume).samples), samples_in_domain(frame) / 4);
}

}  // namespace
}  // namespace bc
