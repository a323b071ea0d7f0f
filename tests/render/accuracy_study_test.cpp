// The study measures what it claims: finer steps come closer to the reference, and the Pareto
// front holds exactly the settings no other setting beats on both time and accuracy.
#include <gtest/gtest.h>

#include <algorithm>
#include <optional>

#include "host/error.h"
#include "host/render/image.h"
#include "host/study/accuracy_study.h"
#include "tests/render/test_scenes.h"

namespace bc {
namespace {

TEST(AccuracyStudy, FinerStepsAreCloserAndTheParetoFrontIsUndominated) {
  const auto volume = test::smooth_volume({25, 25, 25}, VoxelType::UInt8);
  Scene scene = test::perspective_scene(volume->info(), {-30, -35, 40}, 24, 20);
  scene.render.brick_size = 8;
  StudyOptions o;
  o.runs = 1;
  o.renderers = {"cpu"};
  const auto points = run_study(scene, *volume, o);
  ASSERT_EQ(points.size(), study_settings(scene, o).size());
  // Empty until found: a study without these settings must fail here, not compare defaults.
  std::optional<double> coarse, fine;
  for (const auto& p : points) {
    if (p.setting.label == "step=2") coarse = p.rmse;
    if (p.setting.label == "step=0.125") fine = p.rmse;
    EXPECT_GT(p.samples, 0u);
    EXPECT_GE(p.max_abs, p.rmse);
  }
  ASSERT_TRUE(coarse.has_value()) << "no setting labelled step=2";
  ASSERT_TRUE(fine.has_value()) << "no setting labelled step=0.125";
  EXPECT_LT(*fine, *coarse / 4) << "step 1/8 matches the reference's sampling and must be far closer than step 2";
  for (const auto& p : points) {
    bool dominated = false;
    for (const auto& q : points)
      dominated |=
          &q != &p && q.median_ms <= p.median_ms && q.psnr >= p.psnr && (q.median_ms < p.median_ms || q.psnr > p.psnr);
    EXPECT_EQ(p.pareto, !dominated) << p.setting.label;
  }
}

TEST(AccuracyStudy, ImageErrorIsMaxAbsRmseAndPsnr) {
  Image a(2, 1), b(2, 1);
  b.rgba[0] = 0.1f;
  const ImageError e = image_error(b, a);
  EXPECT_NEAR(e.max_abs, 0.1, 1e-7);
  EXPECT_NEAR(e.rmse, 0.1 / std::sqrt(8.0), 1e-7);
  EXPECT_NEAR(e.psnr, 20 * std::log10(1 / e.rmse), 1e-9);
}

// contract §12: the jitter axis pairs each step with and without jitter; --axes keeps only the
// axes named.
TEST(AccuracyStudy, EverySettingIsOnANamedAxisAndAnUnknownAxisIsRefusedByName) {
  const auto volume = test::smooth_volume({17, 17, 17}, VoxelType::UInt8);
  const Scene scene = test::perspective_scene(volume->info(), {-30, -35, 40}, 16, 12);
  StudyOptions o;
  o.renderers = {"cpu", "vulkan"};
  for (const StudySetting& s : study_settings(scene, o))
    EXPECT_NE(std::find(kStudyAxes.begin(), kStudyAxes.end(), s.axis), kStudyAxes.end()) << s.axis;
  // "baseline,lod" as one word used to select nothing and run nothing, silently.
  o.axes = {"baseline,lod"};
  try {
    run_study(scene, *volume, o);
    ADD_FAILURE() << "an unknown axis was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("unknown axis \"baseline,lod\""), std::string::npos) << e.what();
  }
}

TEST(AccuracyStudy, AxesKeepOnlyTheirSettingsAndJitterPairsEachStep) {
  const auto volume = test::smooth_volume({17, 17, 17}, VoxelType::UInt8);
  Scene scene = test::perspective_scene(volume->info(), {-30, -35, 40}, 16, 12);
  StudyOptions o;
  o.runs = 1;
  o.renderers = {"cpu"};
  o.axes = {"jitter"};
  const auto points = run_study(scene, *volume, o);
  ASSERT_EQ(points.size(), 6u);
  for (std::size_t i = 0; i < points.size(); ++i) {
    EXPECT_EQ(points[i].setting.axis, "jitter");
    EXPECT_EQ(points[i].setting.render.jitter, i % 2 == 1) << points[i].setting.label;
    EXPECT_EQ(points[i].setting.render.step, points[i - i % 2].setting.render.step);
  }
}

// contract §13: the lod axis sweeps the pixel ratio at up to level 4; a larger ratio lets more
// bricks take coarser levels, so it reads no more voxels.
TEST(AccuracyStudy, TheLodAxisReadsFewerVoxelsAsThePixelRatioGrows) {
  const auto volume = test::smooth_volume({33, 33, 33}, VoxelType::UInt8);
  Scene scene = test::perspective_scene(volume->info(), {-60, -70, 80}, 24, 20);
  scene.render.brick_size = 8;
  StudyOptions o;
  o.runs = 1;
  o.renderers = {"cpu"};
  o.axes = {"lod", "baseline"};
  const auto points = run_study(scene, *volume, o);
  ASSERT_EQ(points.size(), 5u);
  EXPECT_EQ(points[0].setting.axis, "baseline");
  for (std::size_t i = 1; i < points.size(); ++i) {
    EXPECT_EQ(points[i].setting.axis, "lod");
    EXPECT_EQ(points[i].setting.render.lod_max_level, 4);
    EXPECT_LE(points[i].voxels_read, points[i - 1].voxels_read) << points[i].setting.label;
    EXPECT_GT(points[i].psnr, 20.0) << points[i].setting.label;
  }
  EXPECT_LT(points[4].voxels_read * 4, points[0].voxels_read) << "ratio 4 must read far fewer voxels";
}

}  // namespace
}  // namespace bc
