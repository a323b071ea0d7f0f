// Transfer functions from presets and ParaView colour-map files (host/scene/tf_sources.h): what
// the scene then evaluates, what is refused and how, and that export then read gives the points.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "host/error.h"
#include "host/io/private_dir.h"
#include "host/scene/scene_parser.h"
#include "host/scene/tf_sources.h"

namespace bc {
namespace {

using nlohmann::json;

json scene_with_tf(const json& tf) {
  json doc = json::parse(R"({
    "volume": {"procedural": "marschner-lobb", "dims": [9, 9, 9]},
    "camera": {"eye": [30, 30, 30], "target": [4, 4, 4]},
    "image": {"width": 8, "height": 8}
  })");
  doc["transfer_function"] = tf;
  return doc;
}

std::string error_of(const json& doc, const std::filesystem::path& base = "/") {
  try {
    parse_scene(doc, "scene.json", base);
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

void write_text(const std::filesystem::path& p, const std::string& text) { std::ofstream(p) << text; }

TEST(TfPresets, EveryPresetIsAValidTransferFunctionSelectableByName) {
  for (const TfPreset& p : tf_presets()) {
    SCOPED_TRACE(p.name);
    const Scene s = parse_scene(scene_with_tf({{"preset", p.name}}), "scene.json", "/");
    EXPECT_EQ(s.transfer_function.points(), p.points);
    EXPECT_FALSE(s.window.has_value());  // over the scene's (default) window
    EXPECT_EQ(p.points.front().s, 0);
    EXPECT_EQ(p.points.back().s, 1);
  }
  EXPECT_EQ(tf_preset_names(), "grey, ct-bone, mr, viridis, cool-to-warm");
}

TEST(TfPresets, AnUnknownNameListsTheNames) {
  EXPECT_NE(error_of(scene_with_tf({{"preset", "bone"}}))
                .find("scene.json: transfer_function.preset: unknown preset \"bone\" (one of: grey, ct-bone, mr, "
                      "viridis, cool-to-warm)"),
            std::string::npos);
  EXPECT_NE(error_of(scene_with_tf({{"preset", "grey"}, {"points", {{0, 0, 0, 0, 0}}}}))
                .find("transfer_function: needs exactly one of \"points\", \"preset\", \"paraview\""),
            std::string::npos);
}

TEST(TfPresets, AWindowPlacesThePresetInDataValues) {
  const TfPreset& bone = *find_tf_preset("ct-bone");
  // No scene window: the preset's window becomes the scene's, and the points stay as they are.
  Scene s = parse_scene(scene_with_tf({{"preset", "ct-bone"}, {"window", {-1000, 2000}}}), "scene.json", "/");
  ASSERT_TRUE(s.window.has_value());
  EXPECT_EQ(*s.window, (std::array<double, 2>{-1000, 2000}));
  ASSERT_EQ(s.transfer_function.points().size(), bone.points.size());
  for (std::size_t i = 0; i < bone.points.size(); ++i)
    EXPECT_NEAR(s.transfer_function.points()[i].s, bone.points[i].s, 1e-12);
  // A scene window of its own: the same data value gets the same colour and opacity.
  json doc = scene_with_tf({{"preset", "ct-bone"}, {"window", {-1000, 2000}}});
  doc["window"] = {-500, 3000};
  s = parse_scene(doc, "scene.json", "/");
  const TransferFunction preset(bone.points);
  for (double v = -2000; v <= 4000; v += 37.5) {
    const auto got = s.transfer_function.evaluate(std::clamp((v + 500) / 3500, 0.0, 1.0));
    const auto want = preset.evaluate(std::clamp((std::clamp(v, -500.0, 3000.0) + 1000) / 3000, 0.0, 1.0));
    for (int c = 0; c < 4; ++c) EXPECT_NEAR(got[c], want[c], 1e-12) << "value " << v << " channel " << c;
  }
}

TEST(ParaviewMaps, ReadsRgbAndOpacityPointsAtTheirOwnKnots) {
  const PrivateDir dir("brickcast-tf");
  write_text(dir / "map.json", R"([{"Name": "m", "ColorSpace": "RGB", "NanColor": [1, 1, 0],
      "RGBPoints": [10, 0, 0, 1,  30, 1, 0, 0],
      "Points": [10, 0, 0.5, 0,  20, 0.5, 0.5, 0,  30, 1, 0.5, 0]}])");
  // Relative to the scene's folder; no scene window: the map's x range becomes the window.
  const Scene s = parse_scene(scene_with_tf({{"paraview", "map.json"}}), "scene.json", dir.path());
  EXPECT_EQ(*s.window, (std::array<double, 2>{10, 30}));
  const auto mid = s.transfer_function.evaluate(0.5);  // x = 20
  EXPECT_NEAR(mid[0], 0.5, 1e-12);
  EXPECT_NEAR(mid[2], 0.5, 1e-12);
  EXPECT_NEAR(mid[3], 0.5, 1e-12);
  // rescale: the map's range stretched over the scene's window, whatever it is.
  json doc = scene_with_tf({{"paraview", (dir / "map.json").string()}, {"rescale", true}});
  doc["window"] = {0, 1000};
  const Scene r = parse_scene(doc, "scene.json", "/");
  EXPECT_EQ(r.transfer_function.points().front().s, 0);
  EXPECT_EQ(r.transfer_function.points().back().s, 1);
  EXPECT_NEAR(r.transfer_function.evaluate(0.25)[3], 0.25, 1e-12);
}

TEST(ParaviewMaps, AFileOfSeveralMapsNeedsANameAndListsThem) {
  const PrivateDir dir("brickcast-tf");
  write_text(dir / "maps.json", R"([{"Name": "a", "RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1]},
                                    {"Name": "b", "RGBPoints": [0, 1, 0, 0, 1, 0, 1, 0]}])");
  const json doc = scene_with_tf({{"paraview", "maps.json"}});
  EXPECT_NE(error_of(doc, dir.path()).find("holds 2 maps: pick one with transfer_function.name (one of \"a\", \"b\")"),
            std::string::npos)
      << error_of(doc, dir.path());
  const Scene s = parse_scene(scene_with_tf({{"paraview", "maps.json"}, {"name", "b"}}), "scene.json", dir.path());
  EXPECT_EQ(s.transfer_function.evaluate(0.0)[0], 1);  // b starts red
  // Without Points: the grey preset's opacity ramp over the map's range.
  EXPECT_EQ(s.transfer_function.evaluate(0.05)[3], 0);
  EXPECT_NEAR(s.transfer_function.evaluate(1.0)[3], 0.05, 1e-15);
  EXPECT_NE(error_of(scene_with_tf({{"paraview", "maps.json"}, {"name", "c"}}), dir.path())
                .find("no map named \"c\" (the file holds \"a\", \"b\")"),
            std::string::npos);
}

TEST(ParaviewMaps, RefusesWhatItCannotRenderTheSameWithAClearMessage) {
  const PrivateDir dir("brickcast-tf");
  auto error_for = [&](const std::string& text) {
    write_text(dir / "bad.json", text);
    return error_of(scene_with_tf({{"paraview", "bad.json"}}), dir.path());
  };
  const std::string where = "scene.json: transfer_function.paraview: " + (dir / "bad.json").string() + ": map \"m\": ";
  EXPECT_NE(error_for(R"([{"Name": "m", "ColorSpace": "Diverging", "RGBPoints": [0, 0, 0, 1, 1, 1, 0, 0]}])")
                .find(where + "ColorSpace \"Diverging\" is refused: brickcast interpolates colours linearly in RGB"),
            std::string::npos)
      << error_for(R"([{"Name": "m", "ColorSpace": "Diverging", "RGBPoints": [0, 0, 0, 1, 1, 1, 0, 0]}])");
  EXPECT_NE(error_for(R"([{"Name": "m", "ColorSpace": "Lab", "RGBPoints": [0, 0, 0, 1, 1, 1, 0, 0]}])")
                .find("ColorSpace \"Lab\" is refused"),
            std::string::npos);
  EXPECT_NE(error_for(R"([{"Name": "m", "RGBPoints": [0, 0, 0, 1, 1, 1, 0, 0],
                          "Points": [0, 0, 0.3, 0, 1, 1, 0.5, 0]}])")
                .find(where + "Points: point 0 has midpoint 0.3 and sharpness 0: only midpoint 0.5 and sharpness 0"),
            std::string::npos);
  EXPECT_NE(error_for(R"([{"Name": "m", "RGBPoints": [1, 0, 0, 1, 0, 1, 0, 0]}])")
                .find(where + "RGBPoints: point 1 has x 0 after 1: x must not decrease"),
            std::string::npos);
  EXPECT_NE(error_for(R"([{"Name": "m", "RGBPoints": [0, 0, 0, 1, 1, 1, 0]}])")
                .find(where + "RGBPoints: must be a non-empty list of 4 numbers a point"),
            std::string::npos);
  EXPECT_NE(
      error_for(R"([{"Name": "m", "RGBPoints": [0, 0, 0, 2, 1, 1, 0, 0]}])").find("has a colour outside [0, 1]: 2"),
      std::string::npos);
  EXPECT_NE(error_for(R"([{"Name": "m", "IndexedColors": [1, 0, 0]}])").find(where + "has no RGBPoints (an indexed"),
            std::string::npos);
  EXPECT_NE(error_of(scene_with_tf({{"paraview", "missing.json"}}), dir.path()).find("cannot open the ParaView"),
            std::string::npos);
  EXPECT_NE(error_for("[[[[").find("bad.json"), std::string::npos);
}

TEST(ParaviewMaps, ExportThenReadGivesTheSamePoints) {
  const PrivateDir dir("brickcast-tf");
  // A step (two points at one s) and uneven knots: both survive.
  const std::vector<TfPoint> points{
      {0, 0, 0, 0, 0},       {0.2, 0.1, 0.2, 0.3, 0}, {0.5, 0.9, 0.1, 0.4, 0.25}, {0.5, 0.2, 0.8, 0.6, 0.75},
      {0.9, 1, 1, 0.5, 0.5}, {1, 1, 1, 1, 1}};
  const double lo = -1024, hi = 3071;
  std::vector<TfPoint> data = points;
  for (TfPoint& p : data) p.s = lo + p.s * (hi - lo);
  write_text(dir / "out.json", paraview_map_json(data, "exported"));
  json doc = scene_with_tf({{"paraview", "out.json"}, {"name", "exported"}});
  doc["window"] = {lo, hi};
  const Scene s = parse_scene(doc, "scene.json", dir.path());
  ASSERT_EQ(s.transfer_function.points().size(), points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const TfPoint& a = s.transfer_function.points()[i];
    EXPECT_NEAR(a.s, points[i].s, 1e-12);
    EXPECT_EQ(a.r, points[i].r);
    EXPECT_EQ(a.g, points[i].g);
    EXPECT_EQ(a.b, points[i].b);
    EXPECT_EQ(a.a, points[i].a);
  }
}

TEST(ParaviewMaps, PointsOverAWindowCutTheMapWhereTheWindowEnds) {
  const std::vector<TfPoint> data{{0, 0, 0, 0, 0}, {100, 1, 1, 1, 1}};
  const auto p = points_over_window(data, 25, 50);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0].s, 0);
  EXPECT_NEAR(p[0].a, 0.25, 1e-15);
  EXPECT_EQ(p[1].s, 1);
  EXPECT_NEAR(p[1].a, 0.5, 1e-15);
}

TEST(ParaviewMaps, TheShippedExampleSceneReadsItsMapRescaledToTheWindow) {
  const Scene s = load_scene(std::filesystem::path(BRICKCAST_SOURCE_DIR) / "scenes/framed.json");
  // scenes/maps/cool-to-warm.json is the cool-to-warm preset exported over [0, 255].
  const auto& want = find_tf_preset("cool-to-warm")->points;
  ASSERT_EQ(s.transfer_function.points().size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i) {
    EXPECT_NEAR(s.transfer_function.points()[i].s, want[i].s, 1e-12);
    EXPECT_EQ(s.transfer_function.points()[i].g, want[i].g);
  }
  EXPECT_FALSE(s.window.has_value());
  EXPECT_EQ(s.framing->view, "front");
}

}  // namespace
}  // namespace bc
