// Real data: the Colin27 MRI (Debian's mricron-data) renders, and its bricked image equals the
// reference on a down-scaled image.
#include <gtest/gtest.h>

#include <filesystem>

#include "agent/cpu/cpu_brick_renderer.h"
#include "agent/reference/reference_renderer.h"
#include "host/composite/cpu_compositor.h"
#include "host/frame/local_frame.h"
#include "host/scene/scene_parser.h"
#include "host/volume/volume_source.h"

namespace bc {
namespace {

TEST(Colin27, BrickedEqualsReferenceOnADownScaledImage) {
  const std::filesystem::path scene_file = std::filesystem::path(BRICKCAST_SOURCE_DIR) / "scenes" / "colin27.json";
  const std::vector<std::string> overrides{"image.width=64", "image.height=64", "render.tau=1", "render.step=1"};
  const Scene scene = load_scene(scene_file, overrides);
  const auto volume = open_volume(scene.volume);
  EXPECT_EQ(volume->info().dims, (Index3{301, 370, 316}));
  const FrameSetup frame(scene, volume->info(), volume->default_window());
  const ReferenceResult ref = render_reference(frame, *volume);
  CpuBrickRenderer renderer(2);
  CpuCompositor compositor;
  const FrameOutput out = render_local_frame(frame, *volume, renderer, compositor);
  EXPECT_EQ(out.stats.samples + out.stats.samples_skipped, ref.samples);
  EXPECT_LE(max_abs_difference(out.image, ref.image), 1e-5);
  double coverage = 0;
  for (std::size_t i = 3; i < out.image.rgba.size(); i += 4) coverage += out.image.rgba[i];
  EXPECT_GT(coverage / (64 * 64), 0.1) << "the brain should cover a good part of the image";
}

}  // namespace
}  // namespace bc
