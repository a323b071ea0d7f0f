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
