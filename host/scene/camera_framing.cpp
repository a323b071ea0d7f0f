#include "host/scene/camera_framing.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>

#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "host/error.h"

namespace bc {

namespace {

constexpr double kDegree = std::numbers::pi / 180.0;

// contract §14's table. Named for the sides of a subject that faces -y with its head at +z and
// its left at +x: DICOM's and ITK's LPS axes, so on an LPS grid each name is its anatomical view.
// top and bottom are front tilted by +-90 degrees, so +x stays on the image's right in all three.
const std::array<NamedView, 7> kViews{{
    {"iso", {0, -1, 0}, {0, 0, 1}, 45.0, 35.264389682754654},  // atan(1/sqrt(2)): eye along (+1, -1, +1)
    {"front", {0, -1, 0}, {0, 0, 1}},
    {"back", {0, 1, 0}, {0, 0, 1}},
    {"left", {1, 0, 0}, {0, 0, 1}},
    {"right", {-1, 0, 0}, {0, 0, 1}},
    {"top", {0, 0, 1}, {0, 1, 0}},
    {"bottom", {0, 0, -1}, {0, -1, 0}},
}};

// A vector for a message, as a person writes it: [0, 0, 1], not [0.0, -0.0, 1.0].
std::string vec_text(const glm::dvec3& v) {
  char buf[96];
  auto n = [](double x) { return x == 0 ? 0.0 : x; };
  std::snprintf(buf, sizeof buf, "[%.10g, %.10g, %.10g]", n(v.x), n(v.y), n(v.z));
  return buf;
}

}  // namespace

std::span<const NamedView> named_views() { return kViews; }

const NamedView* find_view(std::string_view name) {
  for (const NamedView& v : kViews)
    if (name == v.name) return &v;
  return nullptr;
}

std::string view_names() {
  std::string out;
  for (const NamedView& v : kViews) {
    if (!out.empty()) out += ", ";
    out += v.name;
  }
  return out;
}

WorldBox world_domain_box(const VolumeInfo& info) {
  const glm::dvec3 cells(double(info.dims[0] - 1), double(info.dims[1] - 1), double(info.dims[2] - 1));
  return {info.origin, info.origin + cells * info.spacing};
}

bool needs_framing(const CameraRequest& r) {
  return !r.eye || !r.target || (r.projection == Camera::Projection::Orthographic && !r.height);
}

Camera resolve_camera(const CameraRequest& r, const WorldBox& box, int width, int height) {
  Camera c;
  c.projection = r.projection;
  c.fov_y = r.fov_y;
  c.target = r.target.value_or((box.lo + box.hi) * 0.5);
  const Framing& fr = r.framing;

  glm::dvec3 forward, up;
  if (r.eye) {
    // An explicit eye fixes the direction (contract §14: explicit keys win).
    if (*r.eye == c.target) throw Error("camera: eye " + vec_text(*r.eye) + " and target coincide");
    forward = glm::normalize(c.target - *r.eye);
    up = r.up.value_or(glm::dvec3(0, 0, 1));
  } else {
    const NamedView* view = find_view(fr.view);
    if (!view) throw Error("camera.view: unknown view \"" + fr.view + "\" (one of: " + view_names() + ")");
    const glm::dvec3 e0 = view->eye_side, u0 = view->up, r0 = glm::cross(-e0, u0);
    const double az = (view->azimuth + fr.azimuth) * kDegree;
    const double el = std::clamp(view->elevation + fr.elevation, -90.0, 90.0) * kDegree;
    const glm::dvec3 horizontal = std::cos(az) * e0 + std::sin(az) * r0;
    const glm::dvec3 e = std::cos(el) * horizontal + std::sin(el) * u0;
    const glm::dvec3 u = -std::sin(el) * horizontal + std::cos(el) * u0;
    forward = -e;
    const glm::dvec3 right = glm::cross(forward, u);
    const double roll = fr.roll * kDegree;
    up = r.up.value_or(std::cos(roll) * u + std::sin(roll) * right);  // counter-clockwise picture turn
  }
  const glm::dvec3 rc = glm::cross(forward, up);
  if (!(glm::length(rc) > 1e-12 * glm::length(up)))
    throw Error("camera.up: " + vec_text(up) + " is parallel to the view direction " + vec_text(forward));
  // The frame of contract §3, as RayGenerator builds it from eye, target and up.
  const glm::dvec3 right = glm::normalize(rc), up_prime = glm::cross(right, forward);
  c.up = up;

  const double f = fr.zoom * (1.0 - fr.margin);
  const double aspect = double(width) / double(height);
  const double ty = std::tan(c.fov_y * 0.5 * kDegree), tx = ty * aspect;
  double reach = 0;  // the farthest corner from the target
  double dist = -std::numeric_limits<double>::infinity();
  double half_x = 0, half_y = 0;  // orthographic: largest |X| and |Y| over the corners
  for (int i = 0; i < 8; ++i) {
    const glm::dvec3 corner((i & 1) ? box.hi.x : box.lo.x, (i & 2) ? box.hi.y : box.lo.y,
                            (i & 4) ? box.hi.z : box.lo.z);
    const glm::dvec3 q = corner - c.target;
    const double X = glm::dot(q, right), Y = glm::dot(q, up_prime), Z = glm::dot(q, forward);
    reach = std::max(reach, glm::length(q));
    half_x = std::max(half_x, std::abs(X));
    half_y = std::max(half_y, std::abs(Y));
    // The eye distance at which this corner projects exactly onto the fill fraction f.
    dist = std::max(dist, std::max(std::abs(X) / (tx * f), std::abs(Y) / (ty * f)) - Z);
  }
  const bool sphere = fr.fit == Framing::Fit::Sphere;
  if (sphere) {
    // The sphere about the target holding every corner: its silhouette touches f on the
    // narrower image axis, the same at any angle (an orbit does not breathe).
    dist = reach / std::sin(std::atan(f * std::min(tx, ty)));
    half_x = half_y = reach;
  }
  if (!r.eye) {
    // Orthographic rays start on the eye's plane and see only t > 0: put it outside D.
    c.eye = c.target - (c.projection == Camera::Projection::Perspective ? dist : 2.0 * reach) * forward;
  } else {
    c.eye = *r.eye;
  }
  if (r.height)
    c.height = *r.height;
  else if (c.projection == Camera::Projection::Orthographic)
    c.height = 2.0 * std::max(half_y, half_x / aspect) / f;
  if (!(c.height > 0) || !std::isfinite(c.height) || !std::isfinite(glm::length(c.eye))) {
    char buf[128];
    std::snprintf(buf, sizeof buf, "camera: the framing gives no usable camera (zoom %.10g, margin %.10g)", fr.zoom,
                  fr.margin);
    throw Error(buf);
  }
  return c;
}

nlohmann::json camera_json(const Camera& c) {
  nlohmann::json j = {{"projection", c.projection == Camera::Projection::Orthographic ? "orthographic" : "perspective"},
                      {"eye", {c.eye.x, c.eye.y, c.eye.z}},
                      {"target", {c.target.x, c.target.y, c.target.z}},
                      {"up", {c.up.x, c.up.y, c.up.z}}};
  if (c.projection == Camera::Projection::Orthographic)
    j["height"] = c.height;
  else
    j["fov_y"] = c.fov_y;
  return j;
}

}  // namespace bc
