// Issue #18: the Vulkan caster against the closed-form cases of tests/render/closed_form_cases.h
// (worked out from the contract alone), per brick (CPU compositor) and on the whole-frame path
// (renderer and compositor on the device, one submission).
#include <gtest/gtest.h>

#include "agent/vulkan/vulkan_brick_renderer.h"
#include "host/composite/cpu_compositor.h"
#include "host/frame/local_frame.h"
#include "host/vulkan/vulkan_compositor.h"
#include "tests/render/closed_form_check.h"
#include "tests/vulkan/vulkan_test_device.h"

namespace bc {
namespace {

using test::oracle::Case;

class VulkanClosedForm : public ::testing::TestWithParam<Case> {};

TEST_P(VulkanClosedForm, PerBrickRendersTheWorkedOutImage) {
  const Case& c = GetParam();
  const FrameSetup frame = test::oracle::frame_of(c);
  const auto renderer = make_vulkan_brick_renderer(test::vulkan_context());
  CpuCompositor compositor;
  const FrameOutput out = render_local_frame(frame, *c.volume, *renderer, compositor);
  EXPECT_GT(out.stats.bricks_rendered, 1) << "the case must split the rays over bricks";
  // contract §7.3: the samples skipped in empty macrocells are samples in D too.
  test::oracle::expect_image(c, out.image, out.stats.samples + out.stats.samples_skipped, "vulkan per brick");
}

TEST_P(VulkanClosedForm, WholeFrameRendersTheWorkedOutImage) {
  const Case& c = GetParam();
  const FrameSetup frame = test::oracle::frame_of(c);
  const auto renderer = make_vulkan_brick_renderer(test::vulkan_context());
  const auto compositor = make_vulkan_compositor(test::vulkan_context());
  const FrameOutput out = render_local_frame(frame, *c.volume, *renderer, *compositor);
  EXPECT_EQ(out.stats.compositor, compositor->name());
  test::oracle::expect_image(c, out.image, out.stats.samples + out.stats.samples_skipped, "vulkan whole frame");
}

INSTANTIATE_TEST_SUITE_P(Oracle, VulkanClosedForm, ::testing::ValuesIn(test::oracle::closed_form_cases()),
                         [](const auto& info) { return info.param.name; });

}  // namespace
}  // namespace bc
