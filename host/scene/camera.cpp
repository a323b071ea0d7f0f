#include "host/scene/camera.h"

#include <cmath>

#include <glm/geometric.hpp>

#include "host/error.h"

namespace bc {

RayGenerator::RayGenerator(const Camera& camera, int width, int height)
    : camera_(camera), width_(width), height_(height) {
  const glm::dvec3 f = camera.target - camera.eye;
  if (glm::length(f) == 0.0) throw Error("camera: eye and target coincide");
  frame_.forward = glm::normalize(f);
  const glm::dvec3 r = glm::cross(frame_.forward, camera.up);
  if (glm::length(r) == 0.0) throw Error("camera.up: parallel to the view direction");
  frame_.right = glm::normalize(r);
  frame_.up = glm::cross(frame_.right, frame_.forward);
  tan_half_fov_ = std::tan(camera.fov_y * 0.5 * M_PI / 180.0);
}

Ray RayGenerator::ray(int x, int y) const {
  const double aspect = static_cast<double>(width_) / height_;
  const double u = (2.0 * (x + 0.5) / width_ - 1.0) * aspect;
  const double v = 1.0 - 2.0 * (y + 0.5) / height_;
  if (camera_.projection == Camera::Projection::Perspective) {
    const glm::dvec3 d = frame_.forward + u * tan_half_fov_ * frame_.right + v * tan_half_fov_ * frame_.up;
    return {camera_.eye, glm::normalize(d)};
  }
  const double h = camera_.height * 0.5;
  return {camera_.eye + (u * frame_.right + v * frame_.up) * h, frame_.forward};
}

RayGenerator::Projected RayGenerator::project(const glm::dvec3& p) const {
  const glm::dvec3 q = p - camera_.eye;
  const double depth = glm::dot(q, frame_.forward);
  double u = glm::dot(q, frame_.right), v = glm::dot(q, frame_.up);
  Projected out;
  if (camera_.projection == Camera::Projection::Perspective) {
    out.in_front = depth > 0;
    if (!out.in_front) return out;
    u /= depth * tan_half_fov_;
    v /= depth * tan_half_fov_;
  } else {
    u /= camera_.height * 0.5;
    v /= camera_.height * 0.5;
  }
  const double aspect = static_cast<double>(width_) / height_;
  // Inverse of contract §3: u = (2(x+0.5)/W - 1) * W/H, v = 1 - 2(y+0.5)/H.
  out.x = (u / aspect + 1.0) * 0.5 * width_ - 0.5;
  out.y = (1.0 - v) * 0.5 * height_ - 0.5;
  return out;
}

}  // namespace bc
