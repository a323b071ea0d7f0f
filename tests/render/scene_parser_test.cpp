// Scene files: every key of the README is read, and every mistake names its key.
#include <gtest/gtest.h>

#include <fstream>

#include <nlohmann/json.hpp>

#include "host/error.h"
#include "host/scene/scene_parser.h"

namespace bc {
namespace {

using nlohmann::json;

json minimal_scene() {
  return json::parse(R"({
    "volume": {"procedural": "marschner-lobb", "dims": [41, 41, 41], "type": "uint8"},
    "transfer_function": {"points": [[0, 0, 0, 0, 0], [1, 1, 1, 1, 1]]},
    "camera": {"eye": [100, 100, 100], "target": [20, 20, 20], "up": [0, 0, 1], "fov_y": 30},
    "image": {"width": 64, "height": 48}
  })");
}

std::string error_of(const json& doc) {
  try {
    parse_scene(doc, "scene.json", "/data");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(SceneParser, ReadsEveryDocumentedKey) {
  json doc = minimal_scene();
  doc["window"] = {10, 200};
  doc["image"] = json::parse(R"({"width": 71, "height": 33, "background": [0.1, 0.2, 0.3]})");
  // Every value differs from its default, so a key the parser ignored shows as the default.
  doc["camera"] = json::parse(R"({"projection": "orthographic", "eye": [1.5, -2, 3], "target": [4, 5.25, -6],
                                 "up": [0, 1, 0], "fov_y": 55, "height": 12.5})");
  doc["render"] = json::parse(R"({"step": 0.25, "tau": 0.95, "interpolation": "nearest", "tile_format": "rgba16f",
                                 "brick_size": 32, "reference_distance": 2,
                                 "skip_empty": false, "skip_opaque": false, "pass_alpha": false})");
  doc["volume"]["spacing"] = {1, 2, 3};
  doc["volume"]["origin"] = {-1, 0, 1};
  const Scene s = parse_scene(doc, "scene.json", "/data");
  EXPECT_EQ(s.volume.kind, VolumeSpec::Kind::Procedural);
  EXPECT_EQ(s.volume.procedural, "marschner-lobb");
  EXPECT_EQ(s.volume.dims, (Index3{41, 41, 41}));
  EXPECT_EQ(s.volume.spacing->y, 2);
  EXPECT_EQ(s.volume.origin->x, -1);
  EXPECT_EQ((*s.window)[1], 200);
  EXPECT_EQ(s.image.width, 71);
  EXPECT_EQ(s.image.height, 33);
  EXPECT_EQ(s.image.background[0], 0.1);
  EXPECT_EQ(s.image.background[1], 0.2);
  EXPECT_EQ(s.image.background[2], 0.3);
  EXPECT_EQ(s.camera.projection, Camera::Projection::Orthographic);
  EXPECT_EQ(s.camera.eye, glm::dvec3(1.5, -2, 3));
  EXPECT_EQ(s.camera.target, glm::dvec3(4, 5.25, -6));
  EXPECT_EQ(s.camera.up, glm::dvec3(0, 1, 0));
  EXPECT_EQ(s.camera.fov_y, 55);
  EXPECT_EQ(s.camera.height, 12.5);
  EXPECT_FALSE(s.render.skip_empty);
  EXPECT_FALSE(s.render.skip_opaque);
  EXPECT_FALSE(s.render.pass_alpha);
  EXPECT_EQ(s.render.step, 0.25);
  EXPECT_EQ(s.render.tau, 0.95);
  EXPECT_EQ(s.render.interpolation, Interpolation::Nearest);
  EXPECT_EQ(s.render.tile_format, TileFormat::RGBA16F);
  EXPECT_EQ(s.render.brick_size, 32);
  EXPECT_EQ(s.render.reference_distance, 2);
  EXPECT_EQ(s.transfer_function.points().size(), 2u);
  EXPECT_EQ(s.transfer_function.points()[1], (TfPoint{1, 1, 1, 1, 1}));
}

TEST(SceneParser, ReadsThePerspectiveProjectionAndTheSkipFlagsTurnedOn) {
  // The other value of each key above, so neither value is the parser's constant.
  json doc = minimal_scene();
  doc["camera"]["projection"] = "perspective";
  doc["render"] = json::parse(R"({"skip_empty": true, "skip_opaque": true, "pass_alpha": true})");
  const Scene s = parse_scene(doc, "scene.json", "/data");
  EXPECT_EQ(s.camera.projection, Camera::Projection::Perspective);
  EXPECT_EQ(s.camera.eye, glm::dvec3(100, 100, 100));
  EXPECT_EQ(s.camera.target, glm::dvec3(20, 20, 20));
  EXPECT_EQ(s.camera.up, glm::dvec3(0, 0, 1));
  EXPECT_EQ(s.camera.fov_y, 30);
  EXPECT_EQ(s.image.width, 64);
  EXPECT_EQ(s.image.height, 48);
  EXPECT_TRUE(s.render.skip_empty);
  EXPECT_TRUE(s.render.skip_opaque);
  EXPECT_TRUE(s.render.pass_alpha);
}

TEST(SceneParser, RelativeVolumePathsAreTakenFromTheSceneFolder) {
  json doc = minimal_scene();
  doc["volume"] = {{"file", "head.nii.gz"}};
  EXPECT_EQ(parse_scene(doc, "scene.json", "/data").volume.path, std::filesystem::path("/data/head.nii.gz"));
  doc["volume"] = {{"raw", "/abs/v.raw"}, {"dims", {4, 5, 6}}, {"type", "int16"}, {"endian", "big"}};
  const Scene s = parse_scene(doc, "scene.json", "/data");
  EXPECT_EQ(s.volume.path, std::filesystem::path("/abs/v.raw"));
  EXPECT_EQ(s.volume.type, VoxelType::Int16);
  EXPECT_EQ(s.volume.endian, std::endian::big);
}

TEST(SceneParser, UnknownKeysAreErrorsNamingTheKeyPath) {
  json doc = minimal_scene();
  doc["render"] = {{"stepp", 1}};
  EXPECT_EQ(error_of(doc), "scene.json: render.stepp: unknown key");
  doc = minimal_scene();
  doc["colour"] = 1;
  EXPECT_EQ(error_of(doc), "scene.json: colour: unknown key");
}

TEST(SceneParser, WrongTypesAreErrorsNamingTheKey) {
  json doc = minimal_scene();
  doc["image"]["width"] = "wide";
  EXPECT_EQ(error_of(doc), "scene.json: image.width: must be an integer, got \"wide\"");
  doc = minimal_scene();
  doc["camera"]["eye"] = {1, 2};
  EXPECT_NE(error_of(doc).find("camera.eye: must be an array of 3 numbers"), std::string::npos);
}

TEST(SceneParser, OutOfRangeValuesAreErrorsNamingTheKeyAndValue) {
  json doc = minimal_scene();
  doc["render"] = {{"tau", 1.5}};
  EXPECT_NE(error_of(doc).find("render.tau: out of range: 1.5"), std::string::npos);
  doc = minimal_scene();
  doc["render"] = {{"interpolation", "cubic"}};
  EXPECT_NE(error_of(doc).find("render.interpolation: unknown value \"cubic\""), std::string::npos);
  doc = minimal_scene();
  doc["transfer_function"]["points"] = {{0.5, 0, 0, 0, 0}, {0.2, 1, 1, 1, 1}};
  EXPECT_NE(error_of(doc).find("transfer_function.points[1]: s must not decrease"), std::string::npos);
  doc = minimal_scene();
  doc["transfer_function"]["points"] = {{0.5, 0, 0, 0, 1.2}};
  EXPECT_NE(error_of(doc).find("transfer_function.points[0]: values must lie in [0, 1]"), std::string::npos);
  doc = minimal_scene();
  doc["render"] = {{"brick_size", 0}};
  EXPECT_NE(error_of(doc).find("render.brick_size: out of range: 0"), std::string::npos);
}

TEST(SceneParser, ShadingAndPreintegrationKeysHaveTheSpecDefaults) {
  const Scene s = parse_scene(minimal_scene(), "scene.json", "/data");
  EXPECT_FALSE(s.shading.enabled);
  EXPECT_EQ(s.shading.ambient, 0.3);
  EXPECT_EQ(s.shading.diffuse, 0.7);
  EXPECT_EQ(s.shading.specular, 0.3);
  EXPECT_EQ(s.shading.shininess, 32);
  EXPECT_FALSE(s.render.preintegrated);
  EXPECT_EQ(s.render.preintegration_table, 256);
}

TEST(SceneParser, ReadsShadingAndPreintegrationKeys) {
  json doc = minimal_scene();
  doc["shading"] = json::parse(R"({"enabled": true, "ambient": 0.1, "diffuse": 2, "specular": 1000, "shininess": 1})");
  doc["render"] = json::parse(R"({"preintegrated": true, "preintegration_table": 4096})");
  const Scene s = parse_scene(doc, "scene.json", "/data");
  EXPECT_TRUE(s.shading.enabled);
  EXPECT_EQ(s.shading.ambient, 0.1);
  EXPECT_EQ(s.shading.diffuse, 2);
  EXPECT_EQ(s.shading.specular, 1000);
  EXPECT_EQ(s.shading.shininess, 1);
  EXPECT_TRUE(s.render.preintegrated);
  EXPECT_EQ(s.render.preintegration_table, 4096);
}

TEST(SceneParser, BadShadingAndPreintegrationKeysNameTheirPath) {
  auto error_with = [](const char* key, const char* value) {
    json doc = minimal_scene();
    apply_override(doc, std::string(key) + "=" + value);
    return error_of(doc);
  };
  EXPECT_EQ(error_with("shading.enabeld", "true"), "scene.json: shading.enabeld: unknown key");
  EXPECT_EQ(error_with("shading.enabled", "1"), "scene.json: shading.enabled: must be true or false, got 1");
  EXPECT_NE(error_with("shading.ambient", "-0.1").find("shading.ambient: out of range: -0.1"), std::string::npos);
  EXPECT_NE(error_with("shading.specular", "1001").find("shading.specular: out of range: 1001"), std::string::npos);
  EXPECT_NE(error_with("shading.diffuse", "\"x\"").find("shading.diffuse: must be a number"), std::string::npos);
  EXPECT_NE(error_with("shading.shininess", "0.5").find("shading.shininess: out of range: 0.5"), std::string::npos);
  EXPECT_NE(error_with("shading.shininess", "10001").find("shading.shininess: out of range"), std::string::npos);
  EXPECT_EQ(error_with("render.preintegrated", "\"yes\""),
            "scene.json: render.preintegrated: must be true or false, got \"yes\"");
  EXPECT_NE(error_with("render.preintegration_table", "1").find("render.preintegration_table: out of range: 1"),
            std::string::npos);
  EXPECT_NE(error_with("render.preintegration_table", "4097").find("render.preintegration_table: out of range"),
            std::string::npos);
  EXPECT_NE(error_with("render.preintegration_table", "2.5").find("render.preintegration_table: must be an integer"),
            std::string::npos);
  json doc = minimal_scene();
  doc["shading"] = true;
  EXPECT_EQ(error_of(doc), "scene.json: shading: must be an object");
}

TEST(SceneParser, ASizeOneAxisIsRefused) {
  json doc = minimal_scene();
  doc["volume"]["dims"] = {64, 1, 64};
  EXPECT_NE(error_of(doc).find("volume.dims: axis 1 is 1: every axis needs at least 2 grid points"), std::string::npos);
}

// contract §14: an orthographic camera without "height" gets the height that fits the volume.
TEST(SceneParser, OrthographicCameraWithoutHeightIsFitted) {
  json doc = minimal_scene();
  doc["camera"]["projection"] = "orthographic";
  const Scene s = parse_scene(doc, "scene.json", "/data");
  EXPECT_GT(s.camera.height, 0);
  EXPECT_NE(s.camera.height, Camera{}.height);
}

TEST(SceneOverrides, SetReplacesNestedKeysAndCreatesMissingObjects) {
  json doc = minimal_scene();
  apply_override(doc, "render.step=0.25");
  apply_override(doc, "camera.eye=[1,2,3]");
  apply_override(doc, "volume.type=uint16");  // not JSON: taken as a string
  EXPECT_EQ(doc["render"]["step"], 0.25);
  EXPECT_EQ(doc["camera"]["eye"][2], 3);
  EXPECT_EQ(doc["volume"]["type"], "uint16");
  const Scene s = parse_scene(doc, "scene.json", "/data");
  EXPECT_EQ(s.render.step, 0.25);
  EXPECT_EQ(s.volume.type, VoxelType::UInt16);
  EXPECT_THROW(apply_override(doc, "=3"), Error);
  EXPECT_THROW(apply_override(doc, "render.step.x=3"), Error);
}

TEST(SceneFiles, LoadAppliesOverridesAndNamesBadJson) {
  const auto dir = std::filesystem::temp_directory_path() / "brickcast_scene_test";
  std::filesystem::create_directories(dir);
  {
    std::ofstream(dir / "ok.json") << minimal_scene().dump();
    std::ofstream(dir / "bad.json") << "{ not json";
  }
  const std::vector<std::string> overrides{"image.width=7"};
  EXPECT_EQ(load_scene(dir / "ok.json", overrides).image.width, 7);
  try {
    load_scene(dir / "bad.json");
    FAIL() << "bad JSON accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.json: not valid JSON"), std::string::npos);
  }
  EXPECT_THROW(load_scene(dir / "missing.json"), Error);
}

}  // namespace
}  // namespace bc
