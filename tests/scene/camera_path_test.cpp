// Camera paths (contract §16): an orbit turns the eye about the target at a fixed distance; an
// animation blends its keyframes (target and distance linear, view direction slerped, transfer
// function values linear); bad keyframes are errors naming the key.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "host/error.h"
#include "host/scene/camera_path.h"
#include "host/scene/scene_parser.h"

namespace bc {
namespace {

using nlohmann::json;

json scene_doc() {
  return {{"volume", {{"procedural", "shepp-logan"}, {"dims", {9, 9, 9}}}},
          {"transfer_function", {{"points", {{0, 0, 0, 0, 0}, {1, 1, 1, 1, 1}}}}},
          {"camera", {{"eye", {4, -20, 4}}, {"target", {4, 4, 4}}}},
          {"image", {{"width", 8}, {"height", 8}}}};
}

std::string error_of(const json& doc) {
  try {
    parse_scene(doc, "anim.json", ".");
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Orbit, FramesTurnTheEyeAboutTheTargetAtItsDistance) {
  const Scene s = parse_scene(scene_doc(), "t.json", ".");
  const auto frames = orbit_scenes(s, 8, OrbitAxis::Z, std::nullopt);
  ASSERT_EQ(frames.size(), 8u);
  EXPECT_EQ(frames[0].camera.eye, s.camera.eye) << "frame 0 is the scene's own view";
  for (const Scene& f : frames) EXPECT_NEAR(glm::length(f.camera.eye - f.camera.target), 24, 1e-9);
  // A quarter turn counter-clockwise about +z takes -y to +x.
  EXPECT_NEAR(frames[2].camera.eye.x, 4 + 24, 1e-9);
  EXPECT_NEAR(frames[2].camera.eye.y, 4, 1e-9);
  EXPECT_NEAR(frames[2].camera.eye.z, 4, 1e-9);
}

TEST(Orbit, ElevationTiltsTheEyeAboveThePlaneOfTheOrbit) {
  const Scene s = parse_scene(scene_doc(), "t.json", ".");
  for (const Scene& f : orbit_scenes(s, 5, OrbitAxis::Z, 30.0)) {
    const glm::dvec3 rel = f.camera.eye - f.camera.target;
    EXPECT_NEAR(std::asin(rel.z / glm::length(rel)) * 180 / std::numbers::pi, 30, 1e-9);
    EXPECT_NEAR(glm::dot(glm::normalize(f.camera.up), glm::normalize(-rel)), 0, 1e-9) << "up normal to the view";
  }
}

TEST(Animation, KeyframesBlendTargetDistanceDirectionAndTransferFunction) {
  json d = scene_doc();
  d["animation"] = {{"frames", 3},
                    {"keyframes",
                     {{{"time", 0},
                       {"camera", {{"eye", {4, -20, 4}}, {"target", {4, 4, 4}}}},
                       {"transfer_function", {{"points", {{0, 0, 0, 0, 0}, {1, 1, 1, 1, 1}}}}}},
                      {{"time", 2},
                       {"camera", {{"eye", {4 + 12, 4, 4}}, {"target", {4, 4, 4}}}},
                       {"transfer_function", {{"points", {{0, 1, 0, 0, 0.5}, {1, 1, 1, 1, 0.5}}}}}}}}};
  const Scene s = parse_scene(d, "t.json", ".");
  const auto frames = animation_scenes(s);
  ASSERT_EQ(frames.size(), 3u);
  const Camera& mid = frames[1].camera;
  const glm::dvec3 rel = mid.eye - mid.target;
  EXPECT_NEAR(glm::length(rel), 18, 1e-9) << "the distance halfway from 24 to 12";
  EXPECT_NEAR(rel.x / glm::length(rel), std::sqrt(0.5), 1e-9) << "the direction slerped: 45 degrees";
  EXPECT_NEAR(rel.y / glm::length(rel), -std::sqrt(0.5), 1e-9);
  const auto c = frames[1].transfer_function.evaluate(0.0);
  EXPECT_NEAR(c[0], 0.5, 1e-12);
  EXPECT_NEAR(c[3], 0.25, 1e-12);
  EXPECT_NEAR(frames[2].camera.eye.x, 16, 1e-9) << "the last keyframe's own eye";
  EXPECT_NEAR(frames[2].camera.eye.y, 4, 1e-9);
}

TEST(Animation, KeyframesOutOfTimeOrderAreAnErrorNamingTheKey) {
  json d = scene_doc();
  d["animation"] = {{"keyframes", {{{"time", 1}}, {{"time", 0.5}}}}};
  EXPECT_NE(error_of(d).find("animation.keyframes[1].time: 0.5 is not after keyframes[0].time 1"), std::string::npos)
      << error_of(d);
}

TEST(Animation, AKeyframeZoomOfZeroIsAnErrorNamingTheKey) {
  json d = scene_doc();
  d["animation"] = {{"keyframes", {{{"time", 0}, {"camera", {{"zoom", 0}}}}}}};
  EXPECT_NE(error_of(d).find("animation.keyframes[0].camera.zoom: must be greater than 0"), std::string::npos)
      << error_of(d);
}

TEST(Animation, ATransferFunctionOnlyAfterTheFirstKeyframeIsAnError) {
  json d = scene_doc();
  d["animation"] = {{"keyframes", {{{"time", 0}}, {{"time", 1}, {"transfer_function", {{"preset", "grey"}}}}}}};
  EXPECT_NE(error_of(d).find("animation.keyframes[0].transfer_function"), std::string::npos) << error_of(d);
}

TEST(Animation, BlendedPointsKeepAJumpOfEither) {
  const std::vector<TfPoint> a{{0, 0, 0, 0, 0}, {0.5, 0, 0, 0, 0}, {0.5, 1, 1, 1, 1}, {1, 1, 1, 1, 1}};
  const std::vector<TfPoint> b{{0, 0, 0, 0, 0}, {1, 0, 0, 0, 0}};
  const TransferFunction tf(interpolate_points(a, b, 0.5));
  EXPECT_NEAR(tf.evaluate(0.49)[3], 0, 1e-12);
  EXPECT_NEAR(tf.evaluate(0.5)[3], 0.5, 1e-12);
  EXPECT_NEAR(tf.evaluate(0.75)[3], 0.5, 1e-12);
}

}  // namespace
}  // namespace bc
