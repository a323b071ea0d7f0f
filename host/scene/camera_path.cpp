#include "host/scene/camera_path.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>

#include "host/error.h"

namespace bc {

namespace {

// Rodrigues' rotation of v about the unit axis k by `angle` radians.
glm::dvec3 rotate(const glm::dvec3& v, const glm::dvec3& k, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  return v * c + glm::cross(k, v) * s + k * glm::dot(k, v) * (1 - c);
}

// Spherical interpolation of unit vectors; linear (renormalised) when they are nearly parallel,
// and about a perpendicular axis when opposite.
glm::dvec3 slerp(const glm::dvec3& a, const glm::dvec3& b, double w) {
  const double d = std::clamp(glm::dot(a, b), -1.0, 1.0);
  if (d > 1 - 1e-12) return glm::normalize(a + (b - a) * w);
  const double theta = std::acos(d);
  if (std::sin(theta) < 1e-9) {
    glm::dvec3 axis = glm::cross(a, std::abs(a.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0));
    return rotate(a, glm::normalize(axis), theta * w);
  }
  return (a * std::sin((1 - w) * theta) + b * std::sin(w * theta)) / std::sin(theta);
}

// contract §2 evaluation from the left at s (the value just below s; at the first point, its own).
std::array<double, 4> left_value(const TransferFunction& tf, double s) {
  const auto& p = tf.points();
  std::size_t i = 0;
  while (i < p.size() && p[i].s < s) ++i;
  if (i == 0 || i == p.size()) return tf.evaluate(s);
  const TfPoint &a = p[i - 1], &b = p[i];
  const double w = b.s > a.s ? (s - a.s) / (b.s - a.s) : 1.0;
  return {a.r + w * (b.r - a.r), a.g + w * (b.g - a.g), a.b + w * (b.b - a.b), a.a + w * (b.a - a.a)};
}

}  // namespace

Camera interpolate_camera(const Camera& a, const Camera& b, double w) {
  Camera c = a;
  c.target = a.target + (b.target - a.target) * w;
  const glm::dvec3 da = a.target - a.eye, db = b.target - b.eye;
  const double dist = glm::length(da) + (glm::length(db) - glm::length(da)) * w;
  const glm::dvec3 forward = slerp(glm::normalize(da), glm::normalize(db), w);
  c.eye = c.target - forward * dist;
  // The up slerped, then made normal to the view again (contract §3 needs it not parallel).
  glm::dvec3 up = slerp(glm::normalize(a.up), glm::normalize(b.up), w);
  up -= forward * glm::dot(up, forward);
  if (glm::length(up) < 1e-9) up = glm::cross(glm::cross(forward, a.up), forward);
  c.up = glm::normalize(up);
  c.fov_y = a.fov_y + (b.fov_y - a.fov_y) * w;
  c.height = a.height + (b.height - a.height) * w;
  return c;
}

std::vector<TfPoint> interpolate_points(const std::vector<TfPoint>& a, const std::vector<TfPoint>& b, double w) {
  const TransferFunction fa(a), fb(b);
  std::vector<double> knots;
  for (const TfPoint& p : a) knots.push_back(p.s);
  for (const TfPoint& p : b) knots.push_back(p.s);
  std::sort(knots.begin(), knots.end());
  knots.erase(std::unique(knots.begin(), knots.end()), knots.end());
  auto blend = [&](const std::array<double, 4>& x, const std::array<double, 4>& y, double s) {
    TfPoint p{s, 0, 0, 0, 0};
    double* out[4] = {&p.r, &p.g, &p.b, &p.a};
    for (int c = 0; c < 4; ++c)
      *out[c] = std::clamp(x[std::size_t(c)] + (y[std::size_t(c)] - x[std::size_t(c)]) * w, 0.0, 1.0);
    return p;
  };
  std::vector<TfPoint> out;
  for (double s : knots) {
    const auto la = left_value(fa, s), lb = left_value(fb, s), ra = fa.evaluate(s), rb = fb.evaluate(s);
    const TfPoint left = blend(la, lb, s), right = blend(ra, rb, s);
    if (!(left == right) && !out.empty()) out.push_back(left);
    out.push_back(right);
  }
  return out;
}

std::vector<Scene> orbit_scenes(const Scene& scene, int frames, OrbitAxis axis, std::optional<double> elevation) {
  if (frames < 1) throw Error("--orbit " + std::to_string(frames) + ": needs at least 1 frame");
  const Camera& c = scene.camera;
  const glm::dvec3 k = axis == OrbitAxis::Up  ? glm::normalize(c.up)
                       : axis == OrbitAxis::X ? glm::dvec3(1, 0, 0)
                       : axis == OrbitAxis::Y ? glm::dvec3(0, 1, 0)
                                              : glm::dvec3(0, 0, 1);
  glm::dvec3 rel = c.eye - c.target;
  glm::dvec3 up = c.up;
  if (elevation) {
    const glm::dvec3 flat = rel - k * glm::dot(rel, k);
    if (glm::length(flat) < 1e-9 * glm::length(rel))
      throw Error("--elevation: the eye lies on the orbit's axis, so it has no direction to tilt from");
    const double el = *elevation * std::numbers::pi / 180;
    rel = glm::length(rel) * (std::cos(el) * glm::normalize(flat) + std::sin(el) * k);
    // The picture's up stays the axis' side of the view (contract §3: not parallel to it).
    const glm::dvec3 forward = glm::normalize(-rel);
    up = k - forward * glm::dot(k, forward);
    if (glm::length(up) < 1e-9) up = -glm::normalize(flat);  // straight down the axis
    up = glm::normalize(up);
  }
  std::vector<Scene> out;
  for (int i = 0; i < frames; ++i) {
    const double angle = 2 * std::numbers::pi * i / frames;
    Scene s = scene;
    s.animation.reset();
    s.camera.eye = c.target + rotate(rel, k, angle);
    s.camera.up = rotate(up, k, angle);
    out.push_back(std::move(s));
  }
  return out;
}

std::vector<Scene> animation_scenes(const Scene& scene) {
  if (!scene.animation) return {scene};
  const Animation& an = *scene.animation;
  // Each keyframe's camera and points, those it left out held from the one before.
  std::vector<Camera> cameras;
  std::vector<std::optional<std::vector<TfPoint>>> points;
  for (const Keyframe& k : an.keyframes) {
    cameras.push_back(k.has_camera ? k.camera : cameras.empty() ? scene.camera : cameras.back());
    points.push_back(k.points ? k.points : points.empty() ? std::nullopt : points.back());
  }
  const double t0 = an.keyframes.front().time, t1 = an.keyframes.back().time;
  std::vector<Scene> out;
  for (int i = 0; i < an.frames; ++i) {
    const double t = an.frames > 1 ? t0 + (t1 - t0) * i / (an.frames - 1) : t0;
    std::size_t j = 0;
    while (j + 2 < an.keyframes.size() && an.keyframes[j + 1].time <= t) ++j;
    const std::size_t k = std::min(j + 1, an.keyframes.size() - 1);
    const double span = an.keyframes[k].time - an.keyframes[j].time;
    const double w = span > 0 ? std::clamp((t - an.keyframes[j].time) / span, 0.0, 1.0) : 0.0;
    Scene s = scene;
    s.animation.reset();
    s.camera = interpolate_camera(cameras[j], cameras[k], w);
    if (points[j]) {
      s.transfer_function = TransferFunction(interpolate_points(*points[j], *points[k], w));
      s.histogram_tf.reset();
    }
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace bc
