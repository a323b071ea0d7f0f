// The default transfer function from the data (contract §2.1): a volume whose histogram is known
// gets the ramp between its percentiles, in the preset's colours; what the scene key accepts.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "host/error.h"
#include "host/scene/histogram_tf.h"
#include "host/scene/scene_parser.h"
#include "host/scene/tf_sources.h"

namespace bc {
namespace {

using nlohmann::json;

// 1000 values: 600 at 0, 300 at 100, 100 at 200, binned over [0, 200] (bin width 200/256).
ValueHistogram census() {
  ValueHistogram h;
  h.lo = 0;
  h.hi = 200;
  h.counts[0] = 600;
  h.counts[128] = 300;
  h.counts[255] = 100;
  return h;
}

TEST(HistogramTf, TheRampRunsFromTheMedianToThe99thPercentile) {
  const auto points = histogram_tf_points(HistogramTf{}, census(), ValueRange{0, 200});
  // Median: 500 of bin 0's 600 -> 5/6 of its width; 99th: 90 of bin 255's 100 -> 255.9 widths.
  const double w = 200.0 / 256, s0 = (5.0 / 6) * w / 200, s1 = 255.9 * w / 200;
  const TransferFunction tf(points);
  EXPECT_EQ(tf.evaluate(0.0)[3], 0);
  EXPECT_NEAR(tf.evaluate(s0)[3], 0, 1e-12);
  EXPECT_NEAR(tf.evaluate((s0 + s1) / 2)[3], HistogramTf::kOpacity / 2, 1e-12);
  EXPECT_NEAR(tf.evaluate(s1)[3], HistogramTf::kOpacity, 1e-12);
  EXPECT_NEAR(tf.evaluate(1.0)[3], HistogramTf::kOpacity, 1e-12);
  // Grey's colours: s itself from 10 % of the window up.
  const auto c = tf.evaluate(0.55);
  EXPECT_NEAR(c[0], 0.5, 1e-12);
  EXPECT_NEAR(c[1], 0.5, 1e-12);
}

TEST(HistogramTf, PercentilesAndThePresetComeFromTheScene) {
  HistogramTf t;
  t.preset = "viridis";
  t.low = 60;   // all of bin 0: its top edge
  t.high = 90;  // all of bin 128
  const TransferFunction tf(histogram_tf_points(t, census(), ValueRange{0, 200}));
  const double w = 200.0 / 256;
  EXPECT_NEAR(tf.evaluate(1 * w / 200)[3], 0, 1e-12);
  EXPECT_NEAR(tf.evaluate(129 * w / 200)[3], HistogramTf::kOpacity, 1e-12);
  const auto viridis = TransferFunction(find_tf_preset("viridis")->points).evaluate(0.7);
  EXPECT_NEAR(tf.evaluate(0.7)[0], viridis[0], 1e-12);
  EXPECT_NEAR(tf.evaluate(0.7)[2], viridis[2], 1e-12);
}

TEST(HistogramTf, AConstantVolumeGetsAStepNotANan) {
  ValueHistogram h;
  h.lo = h.hi = 7;
  h.counts[0] = 10;
  for (const TfPoint& p : histogram_tf_points(HistogramTf{}, h, ValueRange{7, 7})) {
    EXPECT_GE(p.s, 0);
    EXPECT_LE(p.s, 1);
    EXPECT_GE(p.a, 0);
  }
}

json scene_doc() {
  return {{"volume", {{"procedural", "shepp-logan"}, {"dims", {8, 8, 8}}}},
          {"camera", {{"eye", {20, 3, 3}}, {"target", {3, 3, 3}}}},
          {"image", {{"width", 8}, {"height", 8}}}};
}

TEST(HistogramTf, ASceneWithoutATransferFunctionWaitsForTheHistogram) {
  const Scene s = parse_scene(scene_doc(), "t.json", ".");
  ASSERT_TRUE(s.histogram_tf);
  EXPECT_EQ(s.histogram_tf->preset, "grey");
  EXPECT_EQ(s.histogram_tf->low, 50);
  EXPECT_EQ(s.histogram_tf->high, 99);
  json d = scene_doc();
  d["transfer_function"] = {{"auto", "mr"}, {"percentiles", {70, 99.5}}};
  Scene t = parse_scene(d, "t.json", ".");
  ASSERT_TRUE(t.histogram_tf);
  EXPECT_EQ(t.histogram_tf->preset, "mr");
  EXPECT_EQ(t.histogram_tf->high, 99.5);
  resolve_histogram_tf(t, census(), ValueRange{0, 200});
  EXPECT_FALSE(t.histogram_tf) << "resolved";
}

TEST(HistogramTf, BadAutoKeysAreErrorsNamingTheKey) {
  json d = scene_doc();
  d["transfer_function"] = {{"auto", "plasma"}};
  EXPECT_THROW(
      try { parse_scene(d, "t.json", "."); } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("transfer_function.auto: unknown preset \"plasma\""), std::string::npos)
            << e.what();
        throw;
      },
      Error);
  d["transfer_function"] = {{"auto", "grey"}, {"percentiles", {90, 10}}};
  EXPECT_THROW(
      try { parse_scene(d, "t.json", "."); } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("transfer_function.percentiles"), std::string::npos) << e.what();
        throw;
      },
      Error);
}

}  // namespace
}  // namespace bc
