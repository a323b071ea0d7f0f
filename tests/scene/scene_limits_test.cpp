// Scenes that would crash, hang or exhaust memory are refused before any work, with a message
// giving the figure and the limit.
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "host/error.h"
#include "host/render/frame_setup.h"
#include "host/scene/scene_parser.h"

namespace bc {
namespace {

nlohmann::json base_scene() {
  return nlohmann::json::parse(R"({
    "volume": {"procedural": "marschner-lobb", "dims": [9, 9, 9], "type": "uint8"},
    "transfer_function": {"points": [[0, 0, 0, 0, 0], [1, 1, 1, 1, 1]]},
    "camera": {"eye": [30, 30, 30], "target": [4, 4, 4]},
    "image": {"width": 8, "height": 8}
  })");
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

std::string frame_error(const nlohmann::json& doc, Index3 dims) {
  return error_of([&] {
    const Scene s = parse_scene(doc, "scene.json", "/");
    VolumeInfo info;
    info.dims = dims;
    FrameSetup(s, info, ValueRange{0, 1});
  });
}

TEST(SceneLimits, DeeplyNestedJsonInAFileIsRefusedNotACrash) {
  const std::string file = testing::TempDir() + "/deep_scene.json";
  std::ofstream(file) << "{\"volume\": {\"dims\": " << std::string(200000, '[') << std::string(200000, ']') << "}}";
  const std::string e = error_of([&] { load_scene(file); });
  EXPECT_NE(e.find("nested deeper than 64"), std::string::npos) << e;
  EXPECT_NE(e.find(file), std::string::npos) << e;
}

TEST(SceneLimits, DeeplyNestedJsonInASetOverrideIsRefused) {
  nlohmann::json doc = base_scene();
  const std::string e =
      error_of([&] { apply_override(doc, "volume.dims=" + std::string(100000, '[') + std::string(100000, ']')); });
  EXPECT_NE(e.find("nested deeper than 64"), std::string::npos) << e;
}

TEST(SceneLimits, AWrongTypeDeepInsideAKeyIsReportedWithoutDumpingIt) {
  nlohmann::json doc = base_scene();
  nlohmann::json v = 1;
  for (int i = 0; i < 60; ++i) v = nlohmann::json::array({v, i});
  doc["volume"]["dims"] = v;
  const std::string e = error_of([&] { parse_scene(doc, "scene.json", "/"); });
  EXPECT_NE(e.find("scene.json: volume.dims"), std::string::npos) << e;
  EXPECT_LT(e.size(), 300u) << "the message must not print the whole value";
}

TEST(SceneLimits, AStepOfOneBillionthIsRefusedWithItsSamplesPerRay) {
  nlohmann::json doc = base_scene();
  doc["render"] = {{"step", 1e-9}};
  const std::string e = frame_error(doc, {9, 9, 9});
  EXPECT_NE(e.find("render.step"), std::string::npos) << e;
  EXPECT_NE(e.find("samples per ray"), std::string::npos) << e;
  EXPECT_NE(e.find("at most 1000000"), std::string::npos) << e;
}

TEST(SceneLimits, BrickSizeOneOnA2049CubedVolumeIsRefusedWithItsBrickCount) {
  nlohmann::json doc = base_scene();
  doc["render"] = {{"brick_size", 1}};
  const std::string e = frame_error(doc, {2049, 2049, 2049});
  EXPECT_NE(e.find("8589934592 bricks"), std::string::npos) << e;
  EXPECT_NE(e.find("render.brick_size"), std::string::npos) << e;
}

TEST(SceneLimits, AnImageOfMoreThan16384SquaredPixelsIsRefused) {
  nlohmann::json doc = base_scene();
  doc["image"] = {{"width", 65536}, {"height", 65536}};
  const std::string e = frame_error(doc, {9, 9, 9});
  EXPECT_NE(e.find("65536 x 65536"), std::string::npos) << e;
  EXPECT_NE(e.find("at most 268435456"), std::string::npos) << e;
}

TEST(SceneLimits, AMillionTransferFunctionPointsAreRefused) {
  nlohmann::json doc = base_scene();
  nlohmann::json pts = nlohmann::json::array();
  for (int i = 0; i < 1000000; ++i) pts.push_back({0.5, 0, 0, 0, 0});
  doc["transfer_function"]["points"] = pts;
  const std::string e = error_of([&] { parse_scene(doc, "scene.json", "/"); });
  EXPECT_NE(e.find("transfer_function.points: 1000000 control points (at most 4096)"), std::string::npos) << e;
}

TEST(SceneLimits, OrdinaryScenesAreWithinTheLimits) {
  nlohmann::json doc = base_scene();
  doc["render"] = {{"step", 0.01}};
  EXPECT_EQ(frame_error(doc, {4096, 4096, 4096}), "no error");
}

}  // namespace
}  // namespace bc

namespace bc {
namespace {

TEST(SceneKeys, AxesAndLevelOfDetailKeysOutOfTheirRangeAreRefusedNamingTheKey) {
  nlohmann::json doc = base_scene();
  doc["volume"]["axes"] = "xyz";  // a procedural volume has no stored order
  EXPECT_NE(error_of([&] { parse_scene(doc, "scene.json", "/"); }).find("volume.axes"), std::string::npos);
  doc = base_scene();
  doc["volume"] = {{"zarr", "/v.zarr"}, {"axes", "yxz"}};
  EXPECT_NE(error_of([&] { parse_scene(doc, "scene.json", "/"); }).find("volume.axes"), std::string::npos);
  doc = base_scene();
  doc["render"]["lod_max_level"] = 31;
  EXPECT_NE(error_of([&] { parse_scene(doc, "scene.json", "/"); }).find("render.lod_max_level"), std::string::npos);
  doc = base_scene();
  doc["render"]["lod_pixel_ratio"] = 0;
  EXPECT_NE(error_of([&] { parse_scene(doc, "scene.json", "/"); }).find("render.lod_pixel_ratio"), std::string::npos);
  doc = base_scene();
  doc["render"]["lod_max_level"] = 2;
  doc["render"]["lod_pixel_ratio"] = 0.5;
  const Scene s = parse_scene(doc, "scene.json", "/");
  EXPECT_EQ(s.render.lod_max_level, 2);
  EXPECT_EQ(s.render.lod_pixel_ratio, 0.5);
}

}  // namespace
}  // namespace bc
