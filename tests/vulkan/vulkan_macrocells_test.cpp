// contract §7.3 in the Vulkan caster: rays skip the empty macrocells inside a brick (the CPU
// caster's ranges and empty test, uploaded), so the image is the one without skipping bit for
// bit, equal to the reference within 1e-5, with fewer samples taken and taken plus skipped the
// reference's; on the per-brick path (CPU compositor) and the whole-frame one (Vulkan
// compositor).
#include <gtest/gtest.h>

#include <string>

#include "agent/reference/reference_renderer.h"
#include "agent/vulkan/vulkan_brick_renderer.h"
#include "host/composite/cpu_compositor.h"
#include "host/frame/local_frame.h"
#include "host/render/domain_samples.h"
#include "host/vulkan/vulkan_compositor.h"
#include "tests/render/test_scenes.h"
#include "tests/vulkan/vulkan_test_device.h"

namespace bc {
namespace {

FrameOutput render_vulkan(const Scene& scene, const VolumeSource& volume, bool whole_frame) {
  const FrameSetup frame(scene, volume.info(), volume.default_window());
  const auto renderer = make_vulkan_brick_renderer(test::vulkan_context());
  if (whole_frame) {
    const auto compositor = make_vulkan_compositor(test::vulkan_context());
    return render_local_frame(frame, volume, *renderer, *compositor);
  }
  CpuCompositor compositor;
  return render_local_frame(frame, volume, *renderer, compositor);
}

void expect_skipping_exact(Scene scene, const VolumeSource& volume) {
  for (const bool whole_frame : {false, true}) {
    SCOPED_TRACE(whole_frame ? "whole frame" : "per brick");
    scene.render.skip_macrocells = false;
    const FrameOutput off = render_vulkan(scene, volume, whole_frame);
    const FrameSetup without(scene, volume.info(), volume.default_window());
    scene.render.skip_macrocells = true;
    const FrameOutput on = render_vulkan(scene, volume, whole_frame);
    const FrameSetup with(scene, volume.info(), volume.default_window());
    EXPECT_EQ(on.image.rgba, off.image.rgba) << "skipping changed the image";
    EXPECT_EQ(off.stats.samples_skipped, 0u);
    EXPECT_LT(on.stats.samples, off.stats.samples) << "the scene must have empty macrocells";
    EXPECT_EQ(on.stats.samples + on.stats.samples_skipped, off.stats.samples);
    EXPECT_EQ(samples_in_domain(with), samples_in_domain(without)) << "samples_in_volume";
    const ReferenceResult ref = render_reference(with, volume);
    EXPECT_EQ(on.stats.samples + on.stats.samples_skipped, ref.samples) << "the reference's partition";
    EXPECT_LE(max_abs_difference(on.image, ref.image), 1e-5);
  }
}

// rgba32f tiles, no early termination (tau 1): the frame the reference renders.
TEST(VulkanMacrocells, SkippingEqualsTheReferenceAndTakesFewerSamples) {
  const auto u8 = test::blobs_volume({65, 57, 49}, VoxelType::UInt8);
  for (const std::int64_t brick : {16, 32}) {
    SCOPED_TRACE("brick " + std::to_string(brick));
    Scene scene = test::perspective_scene(u8->info(), {-30, -45, 60}, 48, 40);
    scene.transfer_function = test::high_values_only();
    scene.render.brick_size = brick;
    scene.render.tau = 1;
    expect_skipping_exact(scene, *u8);
  }
  const auto f32 = test::blobs_volume({65, 57, 49}, VoxelType::Float32, {0.7, 1.3, 2.1}, {-5, 3, 1});
  Scene ortho = test::orthographic_scene(f32->info(), {0.6, -0.5, -0.62}, 120, 48, 40);
  ortho.transfer_function = test::high_values_only();
  ortho.render.brick_size = 32;
  ortho.render.tau = 1;
  expect_skipping_exact(ortho, *f32);
}

}  // namespace
}  // namespace bc
