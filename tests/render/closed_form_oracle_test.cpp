// Issue #18: the reference and the CPU caster against closed-form expectations worked out
// from the contract alone (tests/render/closed_form_cases.h): constant slabs, ramps, shading,
// rays written by hand for both projections, rays along brick faces and through corners, the
// first sample at t = dt, NaN / +-Inf voxels and a window with lo == hi.
#include <gtest/gtest.h>

#include <cmath>

#include "agent/cpu/cpu_brick_renderer.h"
#include "agent/reference/reference_renderer.h"
#include "host/composite/cpu_compositor.h"
#include "host/frame/local_frame.h"
#include "tests/render/closed_form_check.h"

namespace bc {
namespace {

using test::oracle::Case;

class ClosedForm : public ::testing::TestWithParam<Case> {};

TEST_P(ClosedForm, TheReferenceRendersTheWorkedOutImage) {
  const Case& c = GetParam();
  const FrameSetup frame = test::oracle::frame_of(c);
  const ReferenceResult r = render_reference(frame, *c.volume);
  test::oracle::expect_image(c, r.image, r.samples, "reference");
}

TEST_P(ClosedForm, TheCpuCasterRendersTheWorkedOutImage) {
  const Case& c = GetParam();
  const FrameSetup frame = test::oracle::frame_of(c);
  CpuBrickRenderer renderer(2);
  CpuCompositor compositor;
  const FrameOutput out = render_local_frame(frame, *c.volume, renderer, compositor);
  EXPECT_GT(out.stats.bricks_rendered, 1) << "the case must split the rays over bricks";
  test::oracle::expect_image(c, out.image, out.stats.samples + out.stats.samples_skipped, "cpu");
}

INSTANTIATE_TEST_SUITE_P(Oracle, ClosedForm, ::testing::ValuesIn(test::oracle::closed_form_cases()),
                         [](const auto& info) { return info.param.name; });

}  // namespace
}  // namespace bc
