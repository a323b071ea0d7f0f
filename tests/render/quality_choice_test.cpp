// --quality psnr=DB: the settings chosen on the preview really meet the budget on the full
// render, for two scenes and two budgets.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "agent/cpu/cpu_brick_renderer.h"
#include "agent/reference/reference_renderer.h"
#include "host/composite/cpu_compositor.h"
#include "host/error.h"
#include "host/frame/local_frame.h"
#include "host/render/image.h"
#include "host/scene/scene_parser.h"
#include "host/study/accuracy_study.h"
#include "host/study/quality_choice.h"
#include "host/volume/volume_source.h"
#include "tests/render/test_scenes.h"

namespace bc {
namespace {

double full_psnr(const Scene& scene, const VolumeSource& volume) {
  Scene fine = scene;
  fine.render.step = 0.125;
  fine.render.tau = 1;
  const Image reference = render_reference(FrameSetup(fine, volume.info(), volume.default_window()), volume).image;
  CpuBrickRenderer renderer(2);
  CpuCompositor compositor;
  const FrameOutput out =
      render_local_frame(FrameSetup(scene, volume.info(), volume.default_window()), volume, renderer, compositor);
  return image_error(out.image, reference).psnr;
}

Scene marschner_lobb_scene() {
  return parse_scene(nlohmann::json::parse(R"({
    "volume": {"procedural": "marschner-lobb", "dims": [65, 65, 65], "type": "uint8"},
    "transfer_function": {"points": [[0, 0, 0, 0.2, 0.015], [0.46, 0.2, 0.8, 0.3, 0.01], [0.5, 1, 0.9, 0.2, 0.6],
                                     [0.54, 0.9, 0.4, 0.1, 0.01], [1, 1, 1, 1, 0.2]]},
    "camera": {"projection": "orthographic", "eye": [132, 132, 132], "target": [32, 32, 32], "up": [0, 0, 1], "height": 115},
    "image": {"width": 96, "height": 96},
    "render": {"brick_size": 16}
  })"),
                     "quality test", "/");
}

TEST(Quality, ChosenSettingsMeetTheBudgetOnTheFullRender) {
  const auto smooth = test::smooth_volume({41, 41, 41}, VoxelType::UInt8);
  Scene smooth_scene = test::perspective_scene(smooth->info(), {-40, -50, 60}, 96, 80);
  smooth_scene.render.brick_size = 16;
  const Scene ml_scene = marschner_lobb_scene();
  const auto ml = open_volume(ml_scene.volume);
  const std::pair<const Scene*, const VolumeSource*> scenes[] = {{&smooth_scene, smooth.get()}, {&ml_scene, ml.get()}};
  for (const auto& [scene, volume] : scenes)
    for (const double budget : {35.0, 45.0}) {
      const QualityChoice q = choose_settings(*scene, *volume, budget, "cpu", "");
      ASSERT_TRUE(q.met) << "budget " << budget;
      Scene chosen = *scene;
      chosen.render = q.render;
      const double psnr = full_psnr(chosen, *volume);
      EXPECT_GE(psnr, budget) << "step " << q.render.step << " tau " << q.render.tau << " predicted "
                              << q.predicted_psnr;
    }
}

TEST(Quality, TheBudgetIsParsedWithClearErrors) {
  EXPECT_EQ(parse_quality("psnr=42.5"), 42.5);
  EXPECT_THROW(parse_quality("ssim=0.9"), Error);
  EXPECT_THROW(parse_quality("psnr=abc"), Error);
  EXPECT_THROW(parse_quality("psnr=-3"), Error);
}

}  // namespace
}  // namespace bc
