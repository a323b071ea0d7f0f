#pragma once
// The pinhole and orthographic cameras of contract §3, in double precision. Renderers in float
// take their per-ray origin and direction from here, so every renderer shoots the same rays.
#include <glm/vec3.hpp>

namespace bc {

struct Camera {
  enum class Projection { Perspective, Orthographic };
  Projection projection = Projection::Perspective;
  glm::dvec3 eye{0, 0, 0};
  glm::dvec3 target{0, 0, 1};
  glm::dvec3 up{0, 1, 0};
  double fov_y = 30.0;  // degrees, perspective
  double height = 1.0;  // world units, orthographic
};

struct Ray {
  glm::dvec3 origin;
  glm::dvec3 direction;  // unit length
};

// The orthonormal frame of contract §3: forward, right = forward x up, up' = right x forward.
struct CameraFrame {
  glm::dvec3 forward, right, up;
};

class RayGenerator {
 public:
  RayGenerator(const Camera& camera, int width, int height);

  const CameraFrame& frame() const { return frame_; }
  const Camera& camera() const { return camera_; }
  int width() const { return width_; }
  int height() const { return height_; }

  // The ray through pixel (x, y), row 0 at the top (contract §3).
  Ray ray(int x, int y) const;

  // Pixel-space position (x + 0.5, y + 0.5 convention inverted) where world point p projects,
  // and whether it lies in front of the eye (perspective: (p - eye).forward > 0).
  struct Projected {
    double x = 0, y = 0;
    bool in_front = true;
  };
  Projected project(const glm::dvec3& p) const;

 private:
  Camera camera_;
  int width_, height_;
  CameraFrame frame_;
  double tan_half_fov_ = 0;
};

}  // namespace bc
