// contract §14: named views, angles and the fit, checked by projecting the volume's 8 corners
// through the very RayGenerator the renderers use, not by reading the formulas back.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "host/error.h"
#include "host/scene/camera_framing.h"
#include "host/scene/scene_parser.h"

namespace bc {
namespace {

using nlohmann::json;

// An off-centre, anisotropic volume: 65 x 33 x 17 points, spacing (1, 2, 3), origin (-5, 7, 11).
json scene_doc() {
  return json::parse(R"({
    "volume": {"procedural": "marschner-lobb", "dims": [65, 33, 17], "spacing": [1, 2, 3], "origin": [-5, 7, 11]},
    "transfer_function": {"points": [[0, 0, 0, 0, 0], [1, 1, 1, 1, 1]]},
    "camera": {},
    "image": {"width": 320, "height": 180}
  })");
}

std::string error_of(const json& doc) {
  try {
    parse_scene(doc, "scene.json", "/");
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

struct Extent {
  double max_ndc = 0;  // the largest |x| or |y| over the corners, in [-1, 1] image units
  bool all_in_front = true;
};

// The corners of D projected to normalised image coordinates (x right, y up, each in [-1, 1]).
Extent projected_extent(const Scene& s) {
  const RayGenerator rays(s.camera, s.image.width, s.image.height);
  VolumeInfo info;
  info.dims = s.volume.dims;
  info.spacing = *s.volume.spacing;
  info.origin = *s.volume.origin;
  const WorldBox box = world_domain_box(info);
  Extent e;
  for (int i = 0; i < 8; ++i) {
    const glm::dvec3 c((i & 1) ? box.hi.x : box.lo.x, (i & 2) ? box.hi.y : box.lo.y, (i & 4) ? box.hi.z : box.lo.z);
    const auto p = rays.project(c);
    e.all_in_front = e.all_in_front && p.in_front;
    const double x = 2.0 * (p.x + 0.5) / s.image.width - 1.0, y = 1.0 - 2.0 * (p.y + 0.5) / s.image.height;
    e.max_ndc = std::max({e.max_ndc, std::abs(x), std::abs(y)});
  }
  return e;
}

TEST(CameraFraming, TheBoxTouchesTheMarginForEveryViewProjectionAndAspect) {
  for (const NamedView& view : named_views())
    for (const char* projection : {"perspective", "orthographic"})
      for (const auto& [w, h] : {std::pair{320, 180}, std::pair{100, 300}, std::pair{64, 64}}) {
        json doc = scene_doc();
        doc["camera"] = {{"view", view.name}, {"projection", projection}, {"margin", 0.15}};
        doc["image"] = {{"width", w}, {"height", h}};
        const Scene s = parse_scene(doc, "scene.json", "/");
        const Extent e = projected_extent(s);
        SCOPED_TRACE(std::string(view.name) + " " + projection + " " + std::to_string(w) + "x" + std::to_string(h));
        EXPECT_TRUE(e.all_in_front);
        EXPECT_NEAR(e.max_ndc, 1.0 - 0.15, 1e-6);
      }
}

TEST(CameraFraming, AnglesRollAndZoomKeepTheFitExact) {
  json doc = scene_doc();
  doc["camera"] = {{"view", "left"}, {"azimuth", -70}, {"elevation", 25}, {"roll", 33}, {"zoom", 0.5}, {"fov_y", 50}};
  // zoom 0.5 with the default margin 0.1: the box fills 0.45 of the half-image.
  EXPECT_NEAR(projected_extent(parse_scene(doc, "scene.json", "/")).max_ndc, 0.45, 1e-6);
  doc["camera"]["projection"] = "orthographic";
  EXPECT_NEAR(projected_extent(parse_scene(doc, "scene.json", "/")).max_ndc, 0.45, 1e-6);
}

TEST(CameraFraming, ASphereFitFillsTheNarrowAxisWithTheBoundingSphere) {
  json doc = scene_doc();
  doc["camera"] = {{"view", "iso"}, {"fit", "sphere"}, {"margin", 0}};
  const Scene s = parse_scene(doc, "scene.json", "/");
  // The corners lie inside the sphere, so inside the image, but (for this box) not on its edge.
  const Extent e = projected_extent(s);
  EXPECT_LT(e.max_ndc, 1.0);
  const double reach = 0.5 * glm::length(glm::dvec3(64 * 1, 32 * 2, 16 * 3));
  const double half_angle = std::atan(std::tan(15.0 * std::numbers::pi / 180.0));  // fov 30, 320 > 180: y is narrow
  EXPECT_NEAR(glm::length(s.camera.eye - s.camera.target), reach / std::sin(half_angle), 1e-9);
}

TEST(CameraFraming, NamedViewsLookAlongTheirAxesWithPlusXOnTheRightOfFront) {
  auto frame_of = [](const char* view) {
    json doc = scene_doc();
    doc["camera"] = {{"view", view}};
    const Scene s = parse_scene(doc, "scene.json", "/");
    return RayGenerator(s.camera, 320, 180).frame();
  };
  auto near = [](glm::dvec3 a, glm::dvec3 b) { return glm::length(a - b) < 1e-12; };
  EXPECT_TRUE(near(frame_of("front").forward, {0, 1, 0}));
  EXPECT_TRUE(near(frame_of("front").right, {1, 0, 0}));
  EXPECT_TRUE(near(frame_of("front").up, {0, 0, 1}));
  EXPECT_TRUE(near(frame_of("back").forward, {0, -1, 0}));
  EXPECT_TRUE(near(frame_of("left").forward, {-1, 0, 0}));  // the eye on the subject's left, +x
  EXPECT_TRUE(near(frame_of("right").forward, {1, 0, 0}));
  EXPECT_TRUE(near(frame_of("top").forward, {0, 0, -1}));
  EXPECT_TRUE(near(frame_of("top").right, {1, 0, 0}));
  EXPECT_TRUE(near(frame_of("bottom").forward, {0, 0, 1}));
  EXPECT_TRUE(near(frame_of("bottom").right, {1, 0, 0}));
  EXPECT_TRUE(near(frame_of("iso").forward, glm::normalize(glm::dvec3(-1, 1, -1))));
  // Roll 90 turns the picture counter-clockwise: the old right becomes up.
  json doc = scene_doc();
  doc["camera"] = {{"view", "front"}, {"roll", 90}};
  const Scene s = parse_scene(doc, "scene.json", "/");
  EXPECT_TRUE(near(RayGenerator(s.camera, 320, 180).frame().up, {1, 0, 0}));
}

TEST(CameraFraming, NoCameraKeyMeansTheIsoViewWithTheBoxFit) {
  json doc = scene_doc();
  doc.erase("camera");
  const Scene s = parse_scene(doc, "scene.json", "/");
  ASSERT_TRUE(s.framing.has_value());
  EXPECT_EQ(s.framing->view, "iso");
  EXPECT_NEAR(projected_extent(s).max_ndc, 0.9, 1e-6);
  EXPECT_EQ(s.camera.target, glm::dvec3(-5 + 32, 7 + 32, 11 + 24));
}

TEST(CameraFraming, ExplicitEyeTargetAndUpWin) {
  json doc = scene_doc();
  doc["camera"] = {{"view", "top"}, {"eye", {100, 0, 0}}, {"target", {1, 2, 3}}, {"up", {0, 1, 0}}};
  Scene s = parse_scene(doc, "scene.json", "/");
  EXPECT_EQ(s.camera.eye, glm::dvec3(100, 0, 0));
  EXPECT_EQ(s.camera.target, glm::dvec3(1, 2, 3));
  EXPECT_EQ(s.camera.up, glm::dvec3(0, 1, 0));
  EXPECT_FALSE(s.framing.has_value());  // nothing was left to frame
  // An eye alone looks at the volume's centre; an orthographic height left out is fitted.
  doc["camera"] = {{"eye", {100, 0, 0}}, {"projection", "orthographic"}};
  s = parse_scene(doc, "scene.json", "/");
  EXPECT_EQ(s.camera.eye, glm::dvec3(100, 0, 0));
  EXPECT_EQ(s.camera.target, glm::dvec3(27, 39, 35));
  EXPECT_LE(projected_extent(s).max_ndc, 0.9 + 1e-9);
  // A target alone: the view's direction, framed about that point.
  doc["camera"] = {{"view", "front"}, {"target", {0, 0, 0}}};
  s = parse_scene(doc, "scene.json", "/");
  EXPECT_EQ(s.camera.target, glm::dvec3(0, 0, 0));
  EXPECT_NEAR(s.camera.eye.x, 0, 1e-12);
  EXPECT_LT(s.camera.eye.y, 0);
  EXPECT_NEAR(projected_extent(s).max_ndc, 0.9, 1e-6);
}

TEST(CameraFraming, BadKeysAreErrorsNamingTheKey) {
  json doc = scene_doc();
  doc["camera"] = {{"zoom", 0}};
  EXPECT_NE(error_of(doc).find("scene.json: camera.zoom: must be greater than 0"), std::string::npos) << error_of(doc);
  doc["camera"] = {{"zoom", -2}};
  EXPECT_NE(error_of(doc).find("camera.zoom: out of range"), std::string::npos) << error_of(doc);
  doc["camera"] = {{"view", "diagonal"}};
  EXPECT_NE(
      error_of(doc).find("camera.view: unknown view \"diagonal\" (one of: iso, front, back, left, right, top, bottom)"),
      std::string::npos)
      << error_of(doc);
  doc["camera"] = {{"azimuth", "nan"}};
  EXPECT_NE(error_of(doc).find("camera.azimuth: must be a number"), std::string::npos) << error_of(doc);
  doc["camera"] = {{"roll", std::numeric_limits<double>::infinity()}};
  EXPECT_NE(error_of(doc).find("camera.roll: out of range"), std::string::npos) << error_of(doc);
  doc["camera"] = {{"elevation", 91}};
  EXPECT_NE(error_of(doc).find("camera.elevation: out of range"), std::string::npos) << error_of(doc);
  doc["camera"] = {{"margin", 1}};
  EXPECT_NE(error_of(doc).find("camera.margin: must lie in [0, 1)"), std::string::npos) << error_of(doc);
  doc["camera"] = {{"fit", "sphere-ish"}};
  EXPECT_NE(error_of(doc).find("camera.fit: unknown value \"sphere-ish\" (one of: box, sphere)"), std::string::npos)
      << error_of(doc);
  doc["camera"] = {{"view", "top"}, {"up", {0, 0, 1}}};
  EXPECT_NE(error_of(doc).find("scene.json: camera.up: [0, 0, 1] is parallel to the view direction"), std::string::npos)
      << error_of(doc);
  // A volume file that is not there is named when the framing needs its header.
  doc = scene_doc();
  doc["volume"] = {{"file", "/nonexistent/head.nii.gz"}};
  EXPECT_NE(error_of(doc).find("/nonexistent/head.nii.gz"), std::string::npos) << error_of(doc);
}

TEST(CameraFraming, StatsJsonCarriesTheResolvedCamera) {
  json doc = scene_doc();
  doc["camera"] = {{"view", "front"}, {"projection", "orthographic"}};
  const Scene s = parse_scene(doc, "scene.json", "/");
  const json j = camera_json(s.camera);
  EXPECT_EQ(j["projection"], "orthographic");
  EXPECT_EQ(j["target"], json({27.0, 39.0, 35.0}));
  EXPECT_DOUBLE_EQ(j["height"].get<double>(), s.camera.height);
  // Pasted back as an explicit camera it renders the same view.
  doc["camera"] = j;
  const Scene pinned = parse_scene(doc, "scene.json", "/");
  EXPECT_EQ(pinned.camera.eye, s.camera.eye);
  EXPECT_EQ(pinned.camera.up, s.camera.up);
  EXPECT_EQ(pinned.camera.height, s.camera.height);
}

}  // namespace
}  // namespace bc
